// pitwall validate lap: regenerates docs/validation.md and its figures (api/lap_validation.cpp);
// with --quick, the CI form: the quick scenarios and every check on them, no page unless --out.
// pitwall validate lines: the nominal lap of two cars on every public racing line, written to
// docs/validation-lines.md (api/lines_validation.cpp).
#include <iostream>
#include <sstream>

#include "api/lap_validation.hpp"
#include "api/lines_validation.hpp"
#include "cli/command.hpp"
#include "cli/output.hpp"
#include "engine/model/error.hpp"

namespace pitwall::cli {
namespace {

int run_validate_lap(const Args& args, std::ostream& out) {
  api::LapValidationRequest req;
  req.quick = args.has("quick");
  req.car = args.get_or("car", req.car);
  req.regulations = args.get_or("regulations", req.regulations);
  // A quick run must not overwrite the published page: it writes one only where told to.
  req.out_file = args.get_or("out", req.quick ? "" : req.out_file);
  req.img_dir = args.get_or("img-dir", req.quick ? "" : req.img_dir);
  req.step_m = args.number_or("step-m", req.step_m);
  req.fine_step_m = args.number_or("fine-step-m", req.fine_step_m);
  if (!(req.fine_step_m > 0.0 && req.fine_step_m < req.step_m)) {
    throw engine::InputError("--fine-step-m", "must be positive and below --step-m",
                             "0 < fine-step-m < step-m");
  }
  req.time_limit_s = args.number("time-limit-s");
  if (!args.has("quiet")) {
    req.progress = [](const std::string& line) { std::cerr << line << std::endl; };
  }
  const api::Report report = api::validate_lap(req);
  print_report(report, output_options(args), out);
  if (!api::validation_passed(report)) {
    std::cerr << "pitwall validate lap: some checks failed (see the checks table)\n";
    return 1;
  }
  return 0;
}

// --lines A,B,C: names of lines in --lines-dir.
std::vector<std::string> line_names(const std::string& text) {
  std::vector<std::string> out;
  if (!text.empty() && text.back() == ',') {
    throw engine::InputError("--lines", "has an empty name in '" + text + "'",
                             "comma-separated line names, e.g. Monza,Spa");
  }
  std::stringstream ss(text);
  std::string name;
  while (std::getline(ss, name, ',')) {
    if (name.empty()) {
      throw engine::InputError("--lines", "has an empty name in '" + text + "'",
                               "comma-separated line names, e.g. Monza,Spa");
    }
    out.push_back(name);
  }
  if (out.empty()) {
    throw engine::InputError("--lines", "is empty", "comma-separated line names, e.g. Monza,Spa");
  }
  return out;
}

int run_validate_lines(const Args& args, std::ostream& out) {
  api::LinesValidationRequest req;
  req.fields = {"--car-a", "--car-b", "--regulations", "--lines-dir",
                "--lines", "--out",   "--step-m",      "--time-limit-s"};
  req.car_a = args.get_or("car-a", req.car_a);
  req.car_b = args.get_or("car-b", req.car_b);
  req.regulations = args.get_or("regulations", req.regulations);
  req.lines_dir = args.get_or("lines-dir", req.lines_dir);
  if (const auto lines = args.get("lines")) req.lines = line_names(*lines);
  req.out_file = args.get_or("out", req.out_file);
  req.step_m = args.number_or("step-m", req.step_m);
  req.time_limit_s = args.number("time-limit-s");
  if (!args.has("quiet")) {
    req.progress = [](const std::string& line) { std::cerr << line << std::endl; };
  }
  const api::Report report = api::validate_lines(req);
  print_report(report, output_options(args), out);
  return 0;
}

}  // namespace

std::vector<Command> validate_commands() {
  CommandSpec lap{
      "validate lap",
      "regenerate docs/validation.md: the lap solver against the paper and itself",
      "pitwall validate lap [--quick] [--out docs/validation.md] [--img-dir docs/img] "
      "[--car NAME|FILE] [--step-m 5] [--fine-step-m 2.5] [--quiet] [--format table|json|csv]",
      {
          {"quick", "",
           "the quick scenarios only (Fig. 8 on the points bracketing the kink), about 10 s; "
           "writes no page unless --out is given",
           ""},
          {"out", "FILE.md", "the validation document to write",
           "docs/validation.md (none with --quick)"},
          {"img-dir", "DIR", "where the SVG figures go (linked relative to --out)",
           "docs/img (none with --quick)"},
          {"car", "NAME|FILE", "built-in car (data/cars) or car JSON file", "f1-2021"},
          {"regulations", "NAME|FILE", "built-in regulation set or JSON file", "f1-2014-2021"},
          {"step-m", "DS", "step of the lap solves, m", "5"},
          {"fine-step-m", "DS", "second step of the convergence check, m", "2.5"},
          {"time-limit-s", "T", "wall-clock limit of each solve, s", "30"},
          {"quiet", "", "no progress lines on stderr", ""},
      },
      0};
  CommandSpec lines{
      "validate lines",
      "the nominal lap of car A vs car B on every public racing line (docs/validation-lines.md)",
      "pitwall validate lines [--car-a NAME|FILE] [--car-b NAME|FILE] [--lines-dir DIR] "
      "[--lines A,B] [--out FILE.md] [--step-m 5] [--quiet] [--format table|json|csv]",
      {
          {"car-a", "NAME|FILE", "first car: built-in (data/cars) or car JSON file",
           "f1-2021-public"},
          {"car-b", "NAME|FILE", "second car: built-in (data/cars) or car JSON file", "f1-2021"},
          {"regulations", "NAME|FILE", "built-in regulation set or JSON file", "f1-2014-2021"},
          {"lines-dir", "DIR", "folder of racing-line CSV files, each of known race laps",
           api::default_lines_dir().string()},
          {"lines", "A,B", "only these lines of --lines-dir (file names without .csv)", "all"},
          {"out", "FILE.md", "write the table and its notes as a markdown page", ""},
          {"step-m", "DS", "step of the lap solves, m", "5"},
          {"time-limit-s", "T", "wall-clock limit of each solve, s", "30"},
          {"quiet", "", "no progress lines on stderr", ""},
      },
      0};
  return {Command{lap, run_validate_lap}, Command{lines, run_validate_lines}};
}

}  // namespace pitwall::cli
