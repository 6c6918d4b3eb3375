// pitwall lap: one flying lap. Parses the flags into an api::LapRequest; everything else is in
// api/lap_use_case.cpp, which the server calls too.
#include "api/lap_use_case.hpp"
#include "cli/command.hpp"
#include "cli/output.hpp"
#include "engine/model/error.hpp"

namespace pitwall::cli {
namespace {

int run_lap_command(const Args& args, std::ostream& out) {
  api::LapRequest req;
  req.fields = {"--track", "--car", "--regulations", "--method", "--step-m", "--mass-kg"};
  const auto track = args.get("track");
  if (!track) throw engine::InputError("--track", "is required", "a track name or file");
  req.track = *track;
  req.method = args.get_or("method", req.method);
  req.car = args.get_or("car", req.car);
  req.regulations = args.get_or("regulations", req.regulations);
  req.step_m = args.number_or("step-m", req.step_m);
  req.mass_kg = args.number("mass-kg");
  req.trajectory_table = args.has("trajectory");
  print_report(api::run_lap(req), args.get_or("format", "table"), out);
  return 0;
}

}  // namespace

std::vector<Command> lap_commands() {
  CommandSpec spec{
      "lap",
      "simulate one flying lap (qss: full power, unlimited energy)",
      "pitwall lap --track NAME|FILE [--method qss] [--car NAME|FILE] [--regulations NAME|FILE] "
      "[--mass-kg M] [--step-m DS] [--trajectory] [--format table|json|csv]",
      {
          {"track", "NAME|FILE", "built-in track (e.g. bahrain) or track / racing-line file", ""},
          {"method", "qss", "lap simulation method", "qss"},
          {"car", "NAME|FILE", "built-in car (data/cars) or car JSON file", "f1-2021"},
          {"regulations", "NAME|FILE", "built-in regulation set (data/regulations) or JSON file",
           "f1-2014-2021"},
          {"mass-kg", "M", "total mass incl. fuel", "car mass + half the race fuel"},
          {"step-m", "DS", "sample spacing along the line, m", "5"},
          {"trajectory", "", "also print the per-sample trajectory table", ""},
      },
      0};
  return {Command{spec, run_lap_command}};
}

}  // namespace pitwall::cli
