// pitwall car fit | car check: identify a car from measured laps, or compare a car with them.
// Parses the flags into an api::CarFitRequest; everything else is in api/car_fit_use_case.cpp,
// which the server's fit jobs call too.
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "api/car_fit_use_case.hpp"
#include "cli/command.hpp"
#include "cli/output.hpp"
#include "engine/model/error.hpp"

namespace pitwall::cli {
namespace {

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (at <= text.size()) {
    auto end = text.find(',', at);
    if (end == std::string::npos) end = text.size();
    out.push_back(text.substr(at, end - at));
    at = end + 1;
  }
  return out;
}

// A condition flag: one value for every lap, or one per --telemetry, comma-separated.
std::vector<std::optional<double>> per_lap(const Args& args, const std::string& flag,
                                           std::size_t laps) {
  std::vector<std::optional<double>> out(laps);
  const auto text = args.get(flag);
  if (!text) return out;
  const auto parts = split_commas(*text);
  if (parts.size() != 1 && parts.size() != laps) {
    throw engine::InputError("--" + flag,
                             "has " + std::to_string(parts.size()) + " values for " +
                                 std::to_string(laps) + " --telemetry files",
                             "one value for all laps, or one per --telemetry, comma-separated");
  }
  for (std::size_t i = 0; i < laps; ++i) {
    const std::string& p = parts.size() == 1 ? parts[0] : parts[i];
    char* end = nullptr;
    const double v = std::strtod(p.c_str(), &end);
    if (p.empty() || end != p.c_str() + p.size() || !std::isfinite(v)) {
      throw engine::InputError("--" + flag, "'" + p + "' is not a finite number");
    }
    out[i] = v;
  }
  return out;
}

api::CarFitRequest request_from_flags(const Args& args, bool fit) {
  api::CarFitRequest req;
  req.fields.laps = "--telemetry";
  req.fields.track = "--track";
  req.fields.car = "--car";
  req.fields.regulations = "--regulations";
  req.fields.parameters = "--fit";
  req.fields.step_m = "--step-m";
  req.fields.name = "--name";
  req.fields.out = "--out";
  req.fields.plot = "--plot";
  req.fields.time_limit_s = "--time-limit-s";
  req.fields.straight_mode_zones = "--straight-mode-zones";
  const auto files = args.all("telemetry");
  if (files.empty()) {
    throw engine::InputError("--telemetry", "is required",
                             "a FastF1 telemetry CSV file (repeat the flag for more laps)");
  }
  const auto track = args.get("track");
  if (!track) throw engine::InputError("--track", "is required", "a track name or file");
  req.track = *track;
  const auto mass = per_lap(args, "mass-kg", files.size());
  const auto battery = per_lap(args, "battery-mj", files.size());
  const auto init = per_lap(args, "battery-init-mj", files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    api::CarFitLapInput lap;
    lap.telemetry_file = files[i];
    lap.mass_kg = mass[i];
    lap.battery_mj = battery[i];
    lap.battery_init_mj = init[i];
    const std::string which = files.size() > 1 ? " (lap " + std::to_string(i + 1) + ")" : "";
    lap.telemetry_field = "--telemetry " + files[i];
    lap.mass_field = "--mass-kg" + which;
    lap.battery_field = "--battery-mj" + which;
    lap.battery_init_field = "--battery-init-mj" + which;
    lap.overtake = args.has("overtake");
    lap.overtake_field = "--overtake";
    req.laps.push_back(std::move(lap));
  }
  req.car = args.get_or("car", req.car);
  req.regulations = args.get_or("regulations", req.regulations);
  req.straight_mode_zones = args.get_or("straight-mode-zones", "");
  req.step_m = args.number_or("step-m", req.step_m);
  req.time_limit_s = args.number("time-limit-s");
  req.plot_file = args.get_or("plot", "");
  if (fit) {
    if (const auto list = args.get("fit")) req.parameters = split_commas(*list);
    req.name = args.get_or("name", "");
    req.out_file = args.get_or("out", "");
    req.nlp = !args.has("no-nlp");
    // Long work: say where it is (stderr, so --format json stays one document on stdout).
    req.on_progress = [](const std::string& stage, int iteration, double cost) {
      std::cerr << "car fit: stage " << stage << ", iteration " << iteration << ", cost " << cost
                << std::endl;
    };
  }
  return req;
}

int run_car(const Args& args, std::ostream& out, bool fit) {
  const api::CarFitRequest req = request_from_flags(args, fit);
  const api::Report report = fit ? api::run_car_fit(req) : api::run_car_check(req);
  const std::string failure = api::car_fit_failure(report);
  print_report(report, output_options(args), out);
  if (!failure.empty()) {
    std::cerr << "pitwall car " << (fit ? "fit" : "check") << ": "
              << (fit ? "the fit did not converge, no car file written: " : "a lap solve failed: ")
              << failure << "\n";
    return 1;
  }
  return 0;
}

std::vector<FlagSpec> common_flags() {
  return {
      {"telemetry", "FILE.csv",
       "FastF1 get_telemetry() CSV of one measured lap; repeat for more laps (docs/car-fit.md)",
       ""},
      {"track", "NAME|FILE", "the line the laps were driven on: built-in track or racing-line CSV",
       ""},
      {"mass-kg", "M[,M2..]", "mass during the lap incl. driver and fuel, kg (one per lap or all)",
       ""},
      {"battery-mj", "B[,B2..]", "battery energy change Delta E_b of the lap, MJ (< 0 discharges)",
       ""},
      {"battery-init-mj", "E[,E2..]", "battery energy at the lap's start E_b,init, MJ", ""},
      {"regulations", "NAME|FILE", "built-in regulation set (data/regulations) or JSON file",
       "f1-2014-2021"},
      {"overtake", "",
       "every lap with Overtake (2026 C5.2.8(ii), C5.2.10); needs rules with an Overtake curve",
       ""},
      {"straight-mode-zones", "NAME|FILE.json",
       "active-aero zones (2026 B7.1) of a built-in track or track JSON file of the same "
       "circuit, mapped onto the line by lap fraction (a racing line has none)",
       "the line's own"},
      {"step-m", "DS", "sample spacing along the line, m", "5"},
      {"time-limit-s", "T", "wall-clock limit of each lap solve, s", "30"},
      {"plot", "FILE.svg",
       "write measured vs model speed against s (and the g-g diagram beside it, FILE-gg.svg)", ""},
  };
}

}  // namespace

std::vector<Command> car_commands() {
  CommandSpec fit{
      "car fit", "identify a car's envelope and drag from measured laps (FastF1 telemetry)",
      "pitwall car fit --telemetry FILE [--telemetry FILE2 ...] --track T --mass-kg M "
      "--battery-mj B --battery-init-mj E [--car START] [--regulations R] [--overtake] "
      "[--straight-mode-zones TRACK] [--fit c1,c2,...] "
      "[--name NAME] [--out car.json] [--plot fit.svg] [--no-nlp] [--format table|json|csv]",
      common_flags(), 0};
  fit.flags.push_back(
      {"car", "NAME|FILE", "the start car: built-in (data/cars) or car JSON file", "f1-2021"});
  fit.flags.push_back({"fit", "P1,P2,..",
                       "parameters to fit: c1 c2 c3 d1_traction d2_traction d3_traction "
                       "d1_braking d2_braking d3_braking cd0 eta_e k_bb_tot",
                       "c1..c3, d1..d3 traction and braking, cd0"});
  fit.flags.push_back({"name", "NAME", "the fitted car's name", "<start car>-fit"});
  fit.flags.push_back(
      {"out", "FILE.json", "write the fitted car (with its provenance) here, if it converged", ""});
  fit.flags.push_back(
      {"no-nlp", "", "refine on the QSS lap only (fast; skips the lap NLP stage)", ""});
  CommandSpec check{
      "car check", "compare a car with measured laps (no fit): speed, corners, lap time",
      "pitwall car check --telemetry FILE [--telemetry FILE2 ...] --track T --car CAR "
      "--mass-kg M --battery-mj B --battery-init-mj E [--regulations R] [--overtake] "
      "[--straight-mode-zones TRACK] [--plot check.svg] "
      "[--format table|json|csv]",
      common_flags(), 0};
  check.flags.push_back(
      {"car", "NAME|FILE", "the car: built-in (data/cars) or car JSON file", "f1-2021"});
  return {Command{fit, [](const Args& a, std::ostream& o) { return run_car(a, o, true); }},
          Command{check, [](const Args& a, std::ostream& o) { return run_car(a, o, false); }}};
}

}  // namespace pitwall::cli
