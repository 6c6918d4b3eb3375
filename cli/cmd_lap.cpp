// pitwall lap: one flying lap. Parses the flags into an api::LapRequest, naming each member by
// its flag; the checks (the engine's limit tables) and everything else are the lap use case's
// (api/lap_use_case.hpp), which the server calls too.
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <optional>
#include <string>

#include "api/lap_use_case.hpp"
#include "cli/command.hpp"
#include "cli/output.hpp"
#include "engine/lap/lap_limits.hpp"
#include "engine/model/error.hpp"
#include "engine/race/race_limits.hpp"

namespace pitwall::cli {
namespace {

// --fuel-mj and --compare-fuel-mj: an allocation in MJ, or "free" for the free-fuel lap.
void parse_fuel(const Args& args, const std::string& flag, std::optional<double>& mj, bool& free) {
  const auto value = args.get(flag);
  if (!value) return;
  if (*value == api::kFreeFuel) {
    free = true;
    return;
  }
  char* end = nullptr;
  const double x = std::strtod(value->c_str(), &end);
  if (value->empty() || end != value->c_str() + value->size() || !std::isfinite(x)) {
    const auto& fuel = engine::limit_named(engine::lap_inputs_limit_table(), "fuel_j");
    throw engine::InputError(
        "--" + flag, "is '" + *value + "', neither a number nor free",
        engine::limit_text(fuel, "F", 1e-6) + " MJ, or free (the fuel-flow limit only)");
  }
  mj = x;
}

int run_lap_command(const Args& args, std::ostream& out) {
  api::LapRequest req;
  req.fields = {"--track",
                "--car",
                "--regulations",
                "--method",
                "--step-m",
                "--mass-kg",
                "--fuel-mj",
                "--battery-mj",
                "--battery-init-mj",
                "--variant",
                "--laps",
                "--time-limit-s",
                "--compare-fuel-mj",
                "--compare-battery-mj",
                "--compare-mass-kg",
                "--plot",
                "--overtake"};
  const auto track = args.get("track");
  if (!track) throw engine::InputError("--track", "is required", "a track name or file");
  req.track = *track;
  req.method = args.get_or("method", req.method);
  req.car = args.get_or("car", req.car);
  req.regulations = args.get_or("regulations", req.regulations);
  req.step_m = args.number_or("step-m", req.step_m);
  req.mass_kg = args.number("mass-kg");
  parse_fuel(args, "fuel-mj", req.fuel_mj, req.fuel_free);
  req.battery_mj = args.number("battery-mj");
  req.battery_init_mj = args.number("battery-init-mj");
  req.variant = args.get_or("variant", req.variant);
  req.laps = args.whole("laps", engine::limit_named(engine::race_setup_limit_table(), "laps"));
  req.time_limit_s = args.number("time-limit-s");
  req.overtake = args.has("overtake");
  if (args.has("compare-fuel-mj") || args.has("compare-battery-mj") ||
      args.has("compare-mass-kg")) {
    api::LapParameters c;
    parse_fuel(args, "compare-fuel-mj", c.fuel_mj, c.fuel_free);
    c.battery_mj = args.number("compare-battery-mj");
    c.mass_kg = args.number("compare-mass-kg");
    req.compare = c;
  }
  req.plot_file = args.get_or("plot", "");
  req.trajectory_table = args.has("trajectory");
  const OutputOptions output = output_options(args);

  const api::Report report = api::run_lap(req);
  const std::string failure = api::lap_failure(report);
  if (!failure.empty()) {
    // A failed solve: the JSON document still tells what happened; tables would mislead.
    if (output.format == "json") print_report(report, output, out);
    std::cerr << "pitwall lap: the solve failed: " << failure << "\n";
    return 1;
  }
  print_report(report, output, out);
  return 0;
}

}  // namespace

std::vector<Command> lap_commands() {
  CommandSpec spec{
      "lap",
      "minimum-time lap (nlp: Problem 2 at an energy allocation; qss: full power)",
      "pitwall lap --track NAME|FILE [--fuel-mj F|free] [--battery-mj B] [--mass-kg M] "
      "[--battery-init-mj E] [--variant nominal|bounds|in-lap|out-lap] [--method nlp|qss] "
      "[--compare-fuel-mj F] [--compare-battery-mj B] [--compare-mass-kg M] [--plot FILE.svg] "
      "[--step-m DS] [--laps N] [--overtake] [--trajectory] [--format table|json|csv]",
      {
          {"track", "NAME|FILE", "built-in track (e.g. bahrain) or track / racing-line file", ""},
          {"method", "nlp|qss",
           "nlp: minimum-lap-time NLP (Problem 2); qss: full power, unlimited energy", "nlp"},
          {"fuel-mj", "F|free",
           "fuel energy allocation Delta E_f of the lap, MJ; free: no allocation (36), only the "
           "fuel-flow limit (27), the lap burns what makes it fastest",
           "race fuel x H_lhv / race laps"},
          {"battery-mj", "B", "battery allocation Delta E_b, MJ (> 0 charges the store)", "0"},
          {"mass-kg", "M", "total mass incl. fuel, kg", "car mass + half the race fuel"},
          {"battery-init-mj", "E", "initial battery energy E_b,init, MJ (matters with bounds)",
           "2"},
          {"variant", "V",
           "nominal | bounds (battery path bounds 40-41) | in-lap | out-lap | in-lap-bounds | "
           "out-lap-bounds",
           "nominal"},
          {"laps", "N", "race laps for the nominal fuel allocation",
           "the track's race_laps: 57 bahrain, 44 spa"},
          {"compare-fuel-mj", "F|free",
           "solve a second lap at this Delta E_f (or free) and compare", "the lap's"},
          {"compare-battery-mj", "B", "second lap's Delta E_b", "the lap's"},
          {"compare-mass-kg", "M", "second lap's mass", "the lap's"},
          {"plot", "FILE.svg",
           "write the lap plot (paper Fig. 5: speed, PU powers, E_b, accumulated time difference)",
           ""},
          {"overtake", "",
           "a lap with Overtake (2026 C5.2.8(ii), C5.2.10): the Overtake deploy curve and the "
           "recharge bonus; needs rules with an Overtake curve",
           ""},
          {"time-limit-s", "T", "wall-clock limit of each solve, s", "30"},
          {"car", "NAME|FILE", "built-in car (data/cars) or car JSON file", "f1-2021"},
          {"regulations", "NAME|FILE", "built-in regulation set (data/regulations) or JSON file",
           "f1-2014-2021"},
          {"step-m", "DS", "sample spacing along the line, m", "5"},
          {"trajectory", "", "also print the per-node trajectory table", ""},
      },
      0};
  return {Command{spec, run_lap_command}};
}

}  // namespace pitwall::cli
