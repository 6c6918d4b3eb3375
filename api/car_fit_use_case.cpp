#include "api/car_fit_use_case.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "api/car_fit_report.hpp"
#include "api/car_io.hpp"
#include "api/content_hash.hpp"
#include "api/data_dir.hpp"
#include "api/json_fields.hpp"
#include "api/lap_use_case.hpp"
#include "api/telemetry_io.hpp"
#include "api/track_io.hpp"
#include "engine/lap/lap_limits.hpp"
#include "engine/model/error.hpp"
#include "engine/model/track_sampling.hpp"

namespace pitwall::api {
namespace {

using engine::FieldProblem;
using engine::InputError;
using nlohmann::json;
namespace ident = engine::ident;

constexpr double kJPerMj = 1e6;

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string file_sha256(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return sha256_hex(text.str());
}

// Where a car, rule set or line came from: {name, source, sha256 of the file}. A file is named
// by its file name, not its path: the hash identifies it, and a car file travels between
// machines whose paths mean nothing to each other.
json origin(const std::string& name, const std::filesystem::path& path, bool builtin) {
  return {{"name", name},
          {"source", (builtin ? "built-in (" : "file (") + path.filename().string() + ")"},
          {"sha256", file_sha256(path)}};
}

// A built-in name; a backslash makes a path as it does for api/car_io.cpp's car and rules files.
bool is_builtin(const std::string& name_or_path) {
  return name_or_path.find('/') == std::string::npos &&
         name_or_path.find('\\') == std::string::npos && !ends_with(name_or_path, ".json") &&
         !ends_with(name_or_path, ".csv");
}

std::string all_parameter_names() {
  std::string out;
  for (const char* n : {"c1", "c2", "c3", "d1_traction", "d2_traction", "d3_traction", "d1_braking",
                        "d2_braking", "d3_braking", "cd0", "eta_e", "k_bb_tot"}) {
    out += (out.empty() ? "" : ", ") + std::string(n);
  }
  return out;
}

// The conditions of one lap against the car's and the rules' limits.
void check_conditions(const CarFitLapInput& lap, const engine::Car& car,
                      const engine::Regulations& rules, std::vector<FieldProblem>& problems) {
  auto required = [&](const std::optional<double>& v, const std::string& field,
                      const std::string& what) {
    if (!v) problems.push_back({field, "is required", what});
    return v.has_value();
  };
  const double window_mj = rules.battery_window_j / kJPerMj;
  if (lap.overtake && rules.mgu_k_overtake_taper.empty()) {
    problems.push_back({lap.overtake_field,
                        "asks for a lap with Overtake, but regulations '" + rules.name +
                            "' have no Overtake curve (mgu_k.overtake_taper, 2026 C5.2.8(ii))",
                        "regulations with mgu_k.overtake_taper (f1-2026), or no Overtake"});
  }
  if (required(lap.mass_kg, lap.mass_field,
               "the lap's mass incl. driver and fuel, kg (the fuel is not in the telemetry)")) {
    const Range mass = Range::closed(car.mass_car_kg, car.mass_car_kg + car.fuel_tank_capacity_kg);
    if (!(std::isfinite(*lap.mass_kg) && mass.contains(*lap.mass_kg))) {
      problems.push_back({lap.mass_field,
                          "is " + fmt::format("{:.6g}", *lap.mass_kg) + " kg; car '" + car.name +
                              "' weighs " + fmt::format("{:.6g}", car.mass_car_kg) +
                              " kg empty and holds " +
                              fmt::format("{:.6g}", car.fuel_tank_capacity_kg) + " kg of fuel",
                          mass.text("mass_kg")});
    }
  }
  const bool has_battery =
      required(lap.battery_mj, lap.battery_field,
               "the lap's battery energy change Delta E_b, MJ (< 0 discharges)");
  if (has_battery) {
    const Range batt = Range::closed(-window_mj, window_mj);
    if (!(std::isfinite(*lap.battery_mj) && batt.contains(*lap.battery_mj))) {
      problems.push_back({lap.battery_field,
                          "is " + fmt::format("{:.6g}", *lap.battery_mj) +
                              " MJ; the store's window under '" + rules.name + "' is " +
                              fmt::format("{:.6g}", window_mj) + " MJ",
                          batt.text("battery_mj")});
    }
  }
  const bool has_init = required(lap.battery_init_mj, lap.battery_init_field,
                                 "the battery energy at the lap's start E_b,init, MJ");
  if (has_init) {
    const Range init = Range::closed(0.0, window_mj);
    if (!(std::isfinite(*lap.battery_init_mj) && init.contains(*lap.battery_init_mj))) {
      problems.push_back({lap.battery_init_field,
                          "is " + fmt::format("{:.6g}", *lap.battery_init_mj) +
                              " MJ; the store's window under '" + rules.name + "' is " +
                              fmt::format("{:.6g}", window_mj) + " MJ",
                          init.text("battery_init_mj")});
    } else if (has_battery && std::isfinite(*lap.battery_mj)) {
      // The store cannot end the lap outside its window either.
      const double end = *lap.battery_init_mj + *lap.battery_mj;
      if (end < 0.0 || end > window_mj) {
        problems.push_back(
            {lap.battery_field,
             "ends the lap at " + fmt::format("{:.6g}", end) + " MJ (" + lap.battery_init_field +
                 " " + fmt::format("{:.6g}", *lap.battery_init_mj) + " MJ + " +
                 fmt::format("{:.6g}", *lap.battery_mj) + " MJ), outside the store's window",
             "0 <= battery_init_mj + battery_mj <= " + fmt::format("{:.6g}", window_mj) + " MJ"});
      }
    }
  }
}

// The engine names a lap "laps[i]"; the user knows it by its telemetry.
std::vector<FieldProblem> engine_problems(const std::vector<FieldProblem>& in,
                                          const CarFitInputs& inputs) {
  std::vector<FieldProblem> out;
  for (auto p : in) {
    for (std::size_t i = 0; i < inputs.telemetry.size(); ++i) {
      const std::string prefix = "laps[" + std::to_string(i) + "]";
      if (p.field.rfind(prefix, 0) == 0) {
        p.field = inputs.telemetry[i].source + p.field.substr(prefix.size());
        break;
      }
    }
    out.push_back(std::move(p));
  }
  if (out.empty()) out.push_back({"car fit", "the fit refused its input", ""});
  return out;
}

CarFitInputs resolve(const CarFitRequest& req, bool fit) {
  std::vector<FieldProblem> problems;
  const auto& f = req.fields;
  if (req.track.empty()) {
    problems.push_back({f.track, "is required", "a track name or a racing-line CSV file"});
  }
  if (req.laps.empty() || req.laps.size() > kCarFitMaxLaps) {
    problems.push_back({f.laps, "has " + std::to_string(req.laps.size()) + " laps",
                        "1 to " + std::to_string(kCarFitMaxLaps) + " measured laps"});
  }
  // Flags and bodies alike: the engine's ranges, named as the request names them.
  {
    FieldPaths paths;
    paths.bind("step_m", {f.step_m, "step_m", 1.0}, true);
    paths.bind("time_limit_s", {f.time_limit_s, "time_limit_s", 1.0}, true);
    for (auto& p : engine::TrackSampling{req.step_m}.problems(paths.bound_namer()))
      problems.push_back(p);
    if (req.time_limit_s) {
      for (auto& p : engine::SolveBudget{*req.time_limit_s}.problems(paths.bound_namer()))
        problems.push_back(p);
    }
  }
  CarFitInputs in;
  std::vector<ident::FitParameter> parameters;
  if (fit) {
    std::set<std::string> seen;
    for (const auto& name : req.parameters) {
      const auto p = ident::fit_parameter_from_string(name);
      if (!p) {
        problems.push_back({f.parameters, "unknown parameter '" + name + "'",
                            "a comma-separated list of " + all_parameter_names()});
      } else if (!seen.insert(name).second) {
        problems.push_back(
            {f.parameters, "names '" + name + "' twice", "each parameter at most once"});
      } else {
        parameters.push_back(*p);
      }
    }
    if (req.parameters.empty()) parameters = ident::default_fit_parameters();
  } else {
    auto fit_only = [&](bool given, const std::string& field) {
      if (given) problems.push_back({field, "applies to `car fit` only", "not with car check"});
    };
    fit_only(!req.parameters.empty(), f.parameters);
    fit_only(!req.name.empty(), f.name);
    fit_only(!req.out_file.empty(), f.out);
  }
  if (!problems.empty()) throw InputError(std::move(problems));

  // Car and rules first: the conditions are checked against them.
  const auto car_path = car_file(req.car, f.car);
  const json car_doc = read_json_file(car_path, f.car);
  const engine::Car car = car_from_json(car_doc, car_path.string());
  const auto rules_path = regulations_file(req.regulations, f.regulations);
  const engine::Regulations rules =
      regulations_from_json(read_json_file(rules_path, f.regulations), rules_path.string());
  check_car_against_regulations(car, car_path.string(), rules, rules_path.string());
  in.start_car = origin(car.name, car_path, is_builtin(req.car));
  in.regulations = origin(rules.name, rules_path, is_builtin(req.regulations));
  for (const auto& lap : req.laps) check_conditions(lap, car, rules, problems);

  // Every telemetry file, each problem reported (a file's own problems come together).
  for (std::size_t i = 0; i < req.laps.size(); ++i) {
    const auto& lap = req.laps[i];
    try {
      if (lap.telemetry_csv) {
        const std::string name = lap.name.empty() ? "lap " + std::to_string(i + 1) : lap.name;
        try {
          in.telemetry.push_back(read_telemetry_csv(*lap.telemetry_csv, lap.telemetry_field, name));
        } catch (const InputError& e) {
          // Inline CSV: the field is the JSON member, its line or column goes in the message
          // (so that a problem's JSON pointer is the member's).
          for (const auto& q : e.problems()) {
            std::string where =
                q.field.substr(std::min(q.field.size(), lap.telemetry_field.size()));
            if (where.rfind(": ", 0) == 0) where = where.substr(2);
            if (where.rfind(":", 0) == 0) where = "line " + where.substr(1);
            problems.push_back({lap.telemetry_field,
                                where.empty() ? q.message : where + ": " + q.message, q.limit});
          }
        }
      } else if (lap.telemetry_file.empty()) {
        problems.push_back({lap.telemetry_field, "is required", "a FastF1 telemetry CSV file"});
      } else {
        in.telemetry.push_back(read_telemetry_file(lap.telemetry_file, lap.telemetry_field));
      }
    } catch (const InputError& e) {
      problems.insert(problems.end(), e.problems().begin(), e.problems().end());
    }
  }
  if (!problems.empty()) throw InputError(std::move(problems));

  engine::Track track = resolve_track(req.track, req.step_m, f.track);
  const std::filesystem::path track_path =
      ends_with(req.track, ".csv") || ends_with(req.track, ".json")
          ? std::filesystem::path(req.track)
          : builtin_file("tracks", req.track, f.track);
  in.line = origin(track.name, track_path, is_builtin(req.track));
  in.line["length_m"] = track.length_m;
  in.line["step_m"] = track.step_m;
  // Active-aero zones from another description of the circuit, mapped by lap fraction.
  std::vector<engine::TrackZone> zones;
  if (!req.straight_mode_zones.empty()) {
    if (ends_with(req.straight_mode_zones, ".csv")) {
      throw InputError(f.straight_mode_zones,
                       "'" + req.straight_mode_zones + "' is a racing line, which has no zones",
                       "a built-in track or a track JSON file with straight_mode_zones");
    }
    const engine::Track from =
        resolve_track(req.straight_mode_zones, req.step_m, f.straight_mode_zones);
    if (from.straight_mode_zones.empty()) {
      throw InputError(f.straight_mode_zones,
                       "track '" + from.name + "' has no straight_mode_zones",
                       "a built-in track or a track JSON file with straight_mode_zones");
    }
    const double scale = track.length_m / from.length_m;
    json listed = json::array();
    for (const auto& z : from.straight_mode_zones) {
      zones.push_back({z.start_m * scale, z.end_m * scale});
      listed.push_back({{"start_m", zones.back().start_m}, {"end_m", zones.back().end_m}});
    }
    const std::filesystem::path zones_path =
        ends_with(req.straight_mode_zones, ".json")
            ? std::filesystem::path(req.straight_mode_zones)
            : builtin_file("tracks", req.straight_mode_zones, f.straight_mode_zones);
    json source = origin(from.name, zones_path, is_builtin(req.straight_mode_zones));
    source["length_m"] = from.length_m;
    in.line["straight_mode_zones"] = {{"from", source}, {"zones", listed}};
    track.straight_mode_zones = zones;
  }
  // The fit rescales distances to the line, which is only sound for the same circuit's lap.
  for (std::size_t i = 0; i < in.telemetry.size(); ++i) {
    const auto& t = in.telemetry[i];
    const double ratio = t.lap.measured_length_m / track.length_m;
    if (!(std::abs(ratio - 1.0) <= kTelemetryLineMismatchMax)) {
      problems.push_back(
          {req.laps[i].telemetry_field,
           t.source + " measures the lap " + fmt::format("{:.6g}", t.lap.measured_length_m) +
               " m long, line '" + track.name + "' is " + fmt::format("{:.6g}", track.length_m) +
               " m (" + fmt::format("{:.6g}", 100.0 * (ratio - 1.0)) + " %): another circuit?",
           "within " + fmt::format("{:.6g}", 100.0 * kTelemetryLineMismatchMax) +
               " % of the line's length"});
    }
  }
  if (!problems.empty()) throw InputError(std::move(problems));

  auto& p = in.problem;
  // The refinement's many lap solves run on the line at 10 m (engine/ident/car_fit.hpp,
  // refine_track); the requested step polishes and reports.
  constexpr double kRefineStepM = 10.0;
  if (track.step_m < 0.75 * kRefineStepM) {
    p.refine_track = resolve_track(req.track, kRefineStepM, f.track);
    if (!zones.empty()) p.refine_track.straight_mode_zones = zones;
  }
  p.track = std::move(track);
  p.start_car = car;
  p.rules = rules;
  p.parameters = parameters;
  for (std::size_t i = 0; i < req.laps.size(); ++i) {
    ident::MeasuredLapWithConditions m;
    m.lap = in.telemetry[i].lap;
    m.conditions.mass_kg = *req.laps[i].mass_kg;
    m.conditions.battery_delta_j = *req.laps[i].battery_mj * kJPerMj;
    m.conditions.battery_init_j = *req.laps[i].battery_init_mj * kJPerMj;
    m.conditions.overtake = req.laps[i].overtake;
    p.laps.push_back(std::move(m));
  }
  in.options.refine_nlp = req.nlp;
  if (req.time_limit_s) in.options.lap_options.max_cpu_time_s = *req.time_limit_s;
  in.options.on_progress = req.on_progress;
  in.fitted_name = req.name.empty() ? car.name + "-fit" : req.name;
  return in;
}

void write_car_file(const json& car, const std::string& path, const std::string& field) {
  std::ofstream out(path);
  if (!out) throw InputError(field, "cannot write '" + path + "'", "a writable file path");
  out << car.dump(2) << '\n';
  if (!out) throw InputError(field, "cannot write '" + path + "'", "a writable file path");
}

void add_plots(Report& report, const CarFitRequest& req, const CarFitInputs& in,
               const std::vector<SpeedPlotLap>& laps, const engine::Car& car,
               const std::vector<ident::ForcePoints>& points) {
  if (req.plot_file.empty()) return;
  json files = json::array();
  const std::string title = in.problem.track.name + ": measured lap against the model's";
  if (!laps.empty()) {
    svg::write_svg_file(car_fit_speed_chart(title, in.problem.track.length_m, laps), req.plot_file,
                        req.fields.plot);
    files.push_back(req.plot_file);
  } else {
    report.notes.push_back("no speed plot written: no model lap was solved");
  }
  if (!points.empty()) {
    const auto gg = gg_plot_path(req.plot_file);
    svg::write_svg_file(
        car_fit_gg_chart(in.problem.track.name + ": g-g diagram, envelope of " + car.name, car,
                         in.problem.laps.front().conditions.mass_kg, points),
        gg, req.fields.plot);
    files.push_back(gg.string());
  }
  report.document["plot_files"] = files;
  for (const auto& file : files) report.notes.push_back("wrote " + file.get<std::string>());
}

}  // namespace

Report run_car_fit(const CarFitRequest& req) {
  const CarFitInputs in = resolve(req, true);
  const ident::CarFitResult r = ident::fit_car(in.problem, in.options);
  if (r.status == ident::CarFitStatus::kInvalidInput) {
    throw InputError(engine_problems(r.input_problems, in));
  }
  Report report = car_fit_report(in, r);
  if (r.converged() && !req.out_file.empty()) {
    write_car_file(report.document["car"], req.out_file, req.fields.out);
    report.document["car_file"] = req.out_file;
    report.notes.push_back("wrote " + req.out_file);
  } else if (!req.out_file.empty()) {
    report.notes.push_back("no car file written: the fit did not converge");
  }
  std::vector<SpeedPlotLap> laps;
  for (std::size_t i = 0; i < r.comparison.size(); ++i) {
    laps.push_back({in.telemetry[i].lap.name,
                    i < r.start_comparison.size() ? &r.start_comparison[i] : nullptr,
                    &r.comparison[i], r.converged() ? in.fitted_name : "fit (not converged)"});
  }
  engine::Car plotted = r.converged() ? r.car : in.problem.start_car;
  if (r.converged()) plotted.name = in.fitted_name;
  add_plots(report, req, in, laps, plotted, r.force_points);
  report.document["notes"] = report.notes;
  return report;
}

Report run_car_check(const CarFitRequest& req) {
  const CarFitInputs in = resolve(req, false);
  const ident::CarCheckResult r = ident::check_car(in.problem, in.options);
  if (r.status == ident::CarFitStatus::kInvalidInput) {
    throw InputError(engine_problems(r.input_problems, in));
  }
  Report report = car_check_report(in, r);
  std::vector<SpeedPlotLap> laps;
  for (std::size_t i = 0; i < r.comparison.size(); ++i) {
    laps.push_back(
        {in.telemetry[i].lap.name, nullptr, &r.comparison[i], in.problem.start_car.name});
  }
  add_plots(report, req, in, laps, in.problem.start_car, {});
  report.document["notes"] = report.notes;
  return report;
}

void check_car_fit_request(const CarFitRequest& request, bool fit) {
  resolve(request, fit);
}

std::string car_fit_failure(const Report& report) {
  const json& d = report.document;
  if (!d.is_object() || d.value("converged", false)) return {};
  return d.value("status", std::string("failed")) + ": " + d.value("reason", std::string());
}

CarFitRequest car_fit_request_from_json(const json& body, const std::string& source, bool check) {
  std::vector<FieldProblem> problems;
  JsonFields top(&body, source, "", problems);
  if (!top.valid()) throw InputError(source, "must be a JSON object (a car fit request)");
  CarFitRequest req;
  auto& f = req.fields;
  f.laps = top.field("laps");
  f.track = top.field("track");
  f.car = top.field("car");
  f.regulations = top.field("regulations");
  f.parameters = top.field("fit");
  f.step_m = top.field("step_m");
  f.name = top.field("name");
  f.time_limit_s = top.field("time_limit_s");
  f.straight_mode_zones = top.field("straight_mode_zones");
  req.track = top.text("track");
  if (auto z = top.optional_text("straight_mode_zones")) req.straight_mode_zones = *z;
  if (auto c = top.optional_text("car")) req.car = *c;
  if (auto r = top.optional_text("regulations")) req.regulations = *r;
  // A server's files are not the client's, nor the client's the server's: no file paths here.
  for (const auto* key : {"car", "regulations", "track", "straight_mode_zones"}) {
    const json* m = top.member(key);
    if (m != nullptr && m->is_string() && !is_builtin(m->get<std::string>())) {
      top.problem(key, "'" + m->get<std::string>() + "' is a file path",
                  "a built-in name (GET /v1/tracks, /v1/cars, /v1/regulations)");
    }
  }
  // The ranges are the engine's: the track sampling's, a solve's budget and a lap's inputs
  // (engine/lap/lap_limits.hpp); resolve() checks them again for flags, and against the car.
  FieldPaths paths;
  if (auto s = top.optional_engine_number(
          "step_m", engine::limit_named(engine::track_sampling_limit_table(), "step_m"), "step_m",
          paths))
    req.step_m = *s;
  req.time_limit_s = top.optional_engine_number(
      "time_limit_s", engine::limit_named(engine::solve_budget_limit_table(), "time_limit_s"),
      "time_limit_s", paths);
  if (check) {
    for (const auto* key : {"fit", "name", "nlp"}) {
      if (top.member(key) != nullptr) top.problem(key, "applies to car fits only", "not here");
    }
  } else {
    if (auto n = top.optional_text("name")) req.name = *n;
    if (auto n = top.optional_boolean("nlp")) req.nlp = *n;
    if (const json* fit = top.member("fit"); fit != nullptr) {
      if (!fit->is_array() || fit->empty()) {
        top.problem("fit", "must be a non-empty array of parameter names", all_parameter_names());
      } else {
        for (const auto& name : *fit) {
          if (!name.is_string()) {
            top.problem("fit", "must hold strings", all_parameter_names());
            break;
          }
          req.parameters.push_back(name.get<std::string>());
        }
      }
    }
  }
  const json* laps = top.member("laps");
  if (laps == nullptr) {
    top.problem("laps", "is required",
                "an array of 1 to " + std::to_string(kCarFitMaxLaps) +
                    " measured laps {telemetry_csv, mass_kg, ...}");
  } else if (!laps->is_array() || laps->empty() || laps->size() > kCarFitMaxLaps) {
    top.problem("laps", "must be an array of 1 to " + std::to_string(kCarFitMaxLaps) + " laps",
                "1 to " + std::to_string(kCarFitMaxLaps) + " laps");
  } else {
    for (std::size_t i = 0; i < laps->size(); ++i) {
      const std::string at = "laps/" + std::to_string(i);
      JsonFields l(&(*laps)[i], source, at, problems);
      if (!l.valid()) {
        top.problem("laps/" + std::to_string(i), "must be a JSON object",
                    "{telemetry_csv, mass_kg, battery_mj, battery_init_mj[, name]}");
        continue;
      }
      CarFitLapInput lap;
      lap.telemetry_field = l.field("telemetry_csv");
      lap.mass_field = l.field("mass_kg");
      lap.battery_field = l.field("battery_mj");
      lap.battery_init_field = l.field("battery_init_mj");
      lap.overtake_field = l.field("overtake");
      if (auto n = l.optional_text("name")) lap.name = *n;
      if (auto o = l.optional_boolean("overtake")) lap.overtake = *o;
      const json* csv = l.member("telemetry_csv");
      if (csv == nullptr || !csv->is_string() || csv->get<std::string>().empty()) {
        l.problem("telemetry_csv", csv == nullptr ? "is missing" : "must be a non-empty string",
                  "the FastF1 telemetry CSV text of the lap (at most " +
                      std::to_string(kTelemetryMaxBytes) + " bytes)");
      } else {
        lap.telemetry_csv = csv->get<std::string>();
      }
      // Checks against the car and rules follow in resolve().
      FieldPaths lap_paths;
      const auto& inputs = engine::lap_inputs_limit_table();
      const auto read = [&](const char* key, const char* field, double scale) {
        return l.optional_engine_number(key, engine::limit_named(inputs, field), field, lap_paths,
                                        scale);
      };
      lap.mass_kg = read("mass_kg", "mass_kg", 1.0);
      lap.battery_mj = read("battery_mj", "battery_delta_j", 1.0 / kJPerMj);
      lap.battery_init_mj = read("battery_init_mj", "battery_init_j", 1.0 / kJPerMj);
      l.finish();
      const auto si = [](const std::optional<double>& mj) -> std::optional<double> {
        if (mj) return *mj * kJPerMj;
        return std::nullopt;
      };
      for (auto& p :
           engine::LapInputs{std::nullopt, si(lap.battery_mj), lap.mass_kg, si(lap.battery_init_mj)}
               .problems(lap_paths.bound_namer()))
        problems.push_back(std::move(p));
      req.laps.push_back(std::move(lap));
    }
  }
  top.finish();
  const engine::FieldNamer namer = paths.bound_namer();
  for (auto& p : engine::TrackSampling{req.step_m}.problems(namer)) problems.push_back(p);
  if (req.time_limit_s) {
    for (auto& p : engine::SolveBudget{*req.time_limit_s}.problems(namer)) problems.push_back(p);
  }
  if (!problems.empty()) throw InputError(std::move(problems));
  return req;
}

}  // namespace pitwall::api
