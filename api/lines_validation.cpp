#include "api/lines_validation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "api/car_io.hpp"
#include "api/data_dir.hpp"
#include "api/lap_use_case.hpp"
#include "api/markdown.hpp"
#include "api/request_limits.hpp"
#include "api/track_io.hpp"
#include "engine/lap/lap_limits.hpp"
#include "engine/model/error.hpp"
#include "engine/model/track_sampling.hpp"

namespace pitwall::api {
namespace {

namespace fs = std::filesystem;
using engine::InputError;
using nlohmann::json;

// A table cell: the number as `spec` writes it, a dash when there is none (NaN, a lap that did
// not converge).
std::string finite_or_dash(fmt::format_string<double> spec, double x) {
  if (!std::isfinite(x)) return "–";
  return fmt::vformat(fmt::string_view(spec), fmt::make_format_args(x));
}

// A number of a report document; NaN when absent or null (a lap that did not converge).
double num(const json& j, const std::string& key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return j[key].get<double>();
}

json number_or_null(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}

// A member of a report document; null when absent.
const json& member(const json& j, const std::string& key) {
  static const json null;
  return j.is_object() && j.contains(key) ? j[key] : null;
}

struct Line {
  std::string name;  // the file's stem, as race_laps_of knows it
  fs::path file;
  const KnownRaceLaps* laps = nullptr;
};

// The lines to run: every *.csv of the folder (or the requested ones), sorted by name, each
// of known race laps.
std::vector<Line> find_lines(const LinesValidationRequest& req, const fs::path& dir) {
  const auto& f = req.fields;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(f.lines_dir, "'" + dir.string() + "' is not a folder",
                     "a folder of racing-line CSV files");
  }
  std::vector<Line> all;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".csv") {
      all.push_back({e.path().stem().string(), e.path(), nullptr});
    }
  }
  std::sort(all.begin(), all.end(), [](const Line& a, const Line& b) { return a.name < b.name; });
  if (all.empty()) {
    throw InputError(f.lines_dir, "'" + dir.string() + "' holds no .csv racing lines",
                     "a folder of racing-line CSV files");
  }
  std::vector<Line> lines;
  if (req.lines.empty()) {
    lines = all;
  } else {
    std::string names;
    for (const auto& l : all) names += (names.empty() ? "" : ", ") + l.name;
    std::set<std::string> seen;
    for (const auto& want : req.lines) {
      const auto it =
          std::find_if(all.begin(), all.end(), [&](const Line& l) { return l.name == want; });
      if (it == all.end()) {
        throw InputError(f.lines, "no line '" + want + "' in " + dir.string(), "one of " + names);
      }
      if (seen.insert(want).second) lines.push_back(*it);
    }
  }
  for (auto& l : lines) {
    l.laps = race_laps_entry(l.name);
    if (l.laps == nullptr) {
      std::string known;
      for (const auto& k : known_race_laps()) known += (known.empty() ? "" : ", ") + k.names[0];
      throw InputError(f.lines_dir,
                       "line '" + l.name + "' (" + l.file.string() +
                           ") has no known race laps (api::race_laps_of), so its nominal "
                           "allocation is unknown",
                       "a line named as one of: " + known);
    }
  }
  return lines;
}

// The line's tightest radius, from the sampled track's curvature.
double min_radius_m(const engine::Track& track) {
  double k = 0.0;
  for (double c : track.curvature_per_m) k = std::max(k, std::abs(c));
  return k > 0.0 ? 1.0 / k : std::numeric_limits<double>::infinity();
}

struct Runner {
  const LinesValidationRequest& req;
  int count = 0;
  int total = 0;

  void progress(const std::string& line) const {
    if (req.progress) req.progress(line);
  }

  LapRequest lap_request(const Line& line, const std::string& car,
                         const std::string& car_field) const {
    LapRequest r;
    r.track = line.file.string();
    r.car = car;
    r.regulations = req.regulations;
    r.method = "nlp";
    r.step_m = req.step_m;
    r.laps = line.laps->laps;
    r.time_limit_s = req.time_limit_s;
    r.fields.track = req.fields.lines_dir;
    r.fields.car = car_field;
    r.fields.regulations = req.fields.regulations;
    r.fields.step_m = req.fields.step_m;
    r.fields.laps = req.fields.lines_dir;
    r.fields.time_limit_s = req.fields.time_limit_s;
    return r;
  }

  // The nominal lap of `car` on `line`, through the lap use case; for a lap that does not
  // converge also the QSS lap and the free-fuel lap, which say how fast the car can go on the
  // line and how much fuel such a lap burns.
  json lap(const Line& line, const std::string& car, const std::string& car_field) {
    const LapRequest r = lap_request(line, car, car_field);
    const Report rep = run_lap(r);
    const json& d = rep.document;
    const json& sens = member(d, "sensitivities");
    const json& diag = member(d, "diagnostics");
    const bool converged = d.value("converged", false);
    json out{{"car", d.value("car", car)},
             {"status", d.value("status", std::string("failed"))},
             {"converged", converged},
             {"reason", d.value("reason", std::string())},
             {"warnings", d.value("warnings", json::array())},
             {"lap_time_s", number_or_null(num(d, "lap_time_s"))},
             {"top_speed_kph", number_or_null(converged ? num(d, "top_speed_kph") : NAN)},
             {"dt_dmass_s_per_kg", number_or_null(num(sens, "dt_dmass_s_per_kg"))},
             {"dt_dfuel_s_per_mj", number_or_null(num(sens, "dt_dfuel_s_per_mj"))},
             {"fuel_mj", number_or_null(num(member(d, "parameters"), "fuel_mj"))},
             {"mass_kg", number_or_null(num(member(d, "parameters"), "mass_kg"))},
             {"iterations", diag.is_object() ? diag.value("iterations", 0) : 0},
             {"solve_time_s", number_or_null(num(diag, "wall_time_s"))},
             {"diagnosis", nullptr}};
    ++count;
    progress("[" + std::to_string(count) + "/" + std::to_string(total) + "] " + line.name + ", " +
             car + ": " + out["status"].get<std::string>() +
             ", T = " + finite_or_dash("{:.3f}", num(out, "lap_time_s")) + " s, " +
             finite_or_dash("{:.2f}", num(out, "solve_time_s")) + " s");
    if (!converged) {
      LapRequest q;
      q.track = r.track;
      q.car = r.car;
      q.regulations = r.regulations;
      q.method = "qss";
      q.step_m = r.step_m;
      q.fields = r.fields;
      const json qd = run_lap(q).document;
      LapRequest free_lap = r;
      free_lap.fuel_free = true;
      const json fd = run_lap(free_lap).document;
      const bool free_ok = fd.value("converged", false);
      out["diagnosis"] = {
          {"qss_lap_time_s", number_or_null(num(qd, "lap_time_s"))},
          {"qss_fuel_mj", number_or_null(num(qd, "fuel_mj"))},
          {"fuel_power_max_w", number_or_null(num(member(qd, "limits"), "fuel_power_max_w"))},
          {"free_fuel_status", fd.value("status", std::string("failed"))},
          {"free_fuel_lap_time_s", number_or_null(num(fd, "lap_time_s"))},
          {"free_fuel_burned_mj",
           number_or_null(free_ok ? num(member(fd, "energy"), "fuel_mj") : NAN)}};
      progress("    " + line.name + ", " + car + ": QSS lap " +
               finite_or_dash("{:.3f}", num(qd, "lap_time_s")) + " s, free-fuel lap " +
               finite_or_dash("{:.3f}", num(fd, "lap_time_s")) + " s");
    }
    return out;
  }
};

std::string laps_text(const json& l) {
  return std::to_string(l["race_laps"].get<int>()) +
         (l["race_laps_basis"] == race_laps_basis_name(RaceLapsBasis::kRaceDistance) ? " (305 km)"
                                                                                     : "");
}

// Why a lap did not converge, in words, from its diagnosis.
std::string failure_note(const json& line, const json& lap) {
  std::string text = "**" + line["name"].get<std::string>() + ", `" +
                     lap["car"].get<std::string>() + "`**: " + lap["reason"].get<std::string>() +
                     ".";
  const json& g = lap["diagnosis"];
  if (!g.is_object()) return text;
  const double fuel = num(lap, "fuel_mj");
  text += " The QSS lap (full power, unlimited energy) takes " +
          finite_or_dash("{:.3f}", num(g, "qss_lap_time_s")) + " s and burns " +
          finite_or_dash("{:.2f}", num(g, "qss_fuel_mj")) +
          " MJ; the free-fuel lap (only the flow limit) is " +
          g["free_fuel_status"].get<std::string>();
  const double burned = num(g, "free_fuel_burned_mj");
  if (std::isfinite(burned)) {
    text += ", " + finite_or_dash("{:.3f}", num(g, "free_fuel_lap_time_s")) + " s burning " +
            finite_or_dash("{:.2f}", burned) + " MJ";
    if (burned < fuel) {
      text += ", " + finite_or_dash("{:.1f}", 100.0 * burned / fuel) +
              " % of the nominal ΔE_f = " + finite_or_dash("{:.2f}", fuel) +
              " MJ: the allocation is more than this car burns in a lap of this line, and the "
              "equality (36) would have it burn the rest with the engine against the brakes, as "
              "far as the brake balance (51)-(55) allows";
      const double p_max = num(g, "fuel_power_max_w");
      const double lap_s = num(g, "free_fuel_lap_time_s");
      if (std::isfinite(p_max) && p_max > 0.0 && fuel * 1e6 / p_max > lap_s) {
        text += ". At the flow limit P_f,max = " + finite_or_dash("{:.0f}", p_max / 1e3) +
                " kW the allocation takes " + finite_or_dash("{:.1f}", fuel * 1e6 / p_max) +
                " s of full flow, longer than the whole free-fuel lap";
      }
    }
  }
  return text + ".";
}

std::string markdown(const LinesValidationRequest& req, const json& doc,
                     const std::string& lines_dir_text) {
  std::ostringstream md;
  const std::string a = doc["cars"]["a"].get<std::string>();
  const std::string b = doc["cars"]["b"].get<std::string>();
  md << "# Nominal laps on the public racing lines\n\n"
     << "Generated by `" << doc["command"].get<std::string>()
     << "` (api/lines_validation.cpp); do not edit by hand. **Car A `" << a << "`, car B `" << b
     << "`**, regulations `" << doc["regulations"].get<std::string>() << "`, the racing lines of "
     << lines_dir_text << " at Δs = " << finite_or_dash("{:g}", req.step_m)
     << " m. Each lap is `pitwall lap --track LINE.csv --car CAR` (the lap use case): the "
        "minimum-time lap (Problem 2) at the nominal allocation, ΔE_f = race fuel × H_lhv / race "
        "laps, ΔE_b = 0, m = car + half the race fuel, E_b,init = 2 MJ. A car identified on one "
        "track must hold on the others; regenerate this page whenever a car changes.\n\n"
     << "Race laps (api::race_laps_of): the laps of the circuit's Formula 1 Grand Prix; circuits "
        "that never held one take the Sporting Regulations' rule, the fewest laps exceeding "
        "305 km on the line's own length (marked \"305 km\"). The racing lines cut the corners "
        "and run 1-4 % shorter than the official laps, so a Grand Prix's laps make 290-305 km "
        "here and its per-lap fuel is slightly more than on the official layout.\n\n";

  std::vector<std::vector<std::string>> rows;
  for (const auto& l : doc["lines"]) {
    const json &la = l["a"], &lb = l["b"];
    rows.push_back(
        {l["name"].get<std::string>(), finite_or_dash("{:.3f}", num(l, "length_m") / 1000.0),
         laps_text(l), finite_or_dash("{:.1f}", num(l, "race_distance_km")),
         finite_or_dash("{:.1f}", num(l, "min_radius_m")),
         finite_or_dash("{:.3f}", num(la, "lap_time_s")),
         finite_or_dash("{:.3f}", num(lb, "lap_time_s")),
         finite_or_dash("{:+.3f}", num(l, "delta_lap_time_s")),
         finite_or_dash("{:.1f}", num(la, "top_speed_kph")),
         finite_or_dash("{:.1f}", num(lb, "top_speed_kph")),
         finite_or_dash("{:.4f}", num(la, "dt_dmass_s_per_kg")),
         finite_or_dash("{:.4f}", num(lb, "dt_dmass_s_per_kg")),
         finite_or_dash("{:.3f}", num(la, "dt_dfuel_s_per_mj")),
         finite_or_dash("{:.3f}", num(lb, "dt_dfuel_s_per_mj")), la["status"].get<std::string>(),
         lb["status"].get<std::string>(), finite_or_dash("{:.2f}", num(la, "solve_time_s")),
         finite_or_dash("{:.2f}", num(lb, "solve_time_s"))});
  }
  md << md_table({"line", "length [km]", "race laps", "race [km]", "min radius [m]", "T A [s]",
                  "T B [s]", "T B − A [s]", "v_max A [km/h]", "v_max B [km/h]", "dT/dm A [s/kg]",
                  "dT/dm B [s/kg]", "dT/dΔE_f A [s/MJ]", "dT/dΔE_f B [s/MJ]", "status A",
                  "status B", "solve A [s]", "solve B [s]"},
                 rows)
     << "\n";

  md << "dT/dm and dT/dΔE_f are the solver's multipliers at the nominal lap. dT/dΔE_f < 0: the "
        "allocation binds (more fuel, a faster lap). dT/dΔE_f > 0: the allocation is more than "
        "the car's fastest lap of the line burns, the rising branch of Fig. 8 (docs/"
        "validation.md, section 5): the equality (36) makes the lap burn the rest with the "
        "engine against the brakes. Above 1 / P_f,max (0.83 s/MJ) the solver's local minima lie "
        "seconds apart and the lap is an upper bound (docs/lap-solver.md); its warning is listed "
        "below. Solve time is the lap solver's wall time.\n\n";

  std::vector<std::string> notes;
  for (const auto& l : doc["lines"]) {
    const std::string name = l["name"];
    if (!l["note"].get<std::string>().empty()) {
      notes.push_back("**" + name + "**: " + l["race_laps_event"].get<std::string>() + ", " +
                      std::to_string(l["race_laps"].get<int>()) + " laps; " +
                      l["note"].get<std::string>() + ".");
    }
    for (const char* who : {"a", "b"}) {
      const json& lap = l[who];
      if (!lap["converged"].get<bool>()) notes.push_back(failure_note(l, lap));
      for (const auto& w : lap["warnings"]) {
        notes.push_back("**" + name + ", `" + lap["car"].get<std::string>() +
                        "`** (warning): " + w.get<std::string>() + ".");
      }
    }
  }
  if (!notes.empty()) {
    md << "Notes:\n\n";
    for (const auto& n : notes) md << "- " << n << "\n";
    md << "\n";
  }

  std::vector<std::vector<std::string>> laps_rows;
  for (const auto& l : doc["lines"]) {
    laps_rows.push_back({l["name"].get<std::string>(), std::to_string(l["race_laps"].get<int>()),
                         l["race_laps_basis"].get<std::string>(),
                         l["race_laps_event"].get<std::string>(),
                         finite_or_dash("{:.2f}", num(l["a"], "fuel_mj")),
                         finite_or_dash("{:.1f}", num(l["a"], "mass_kg")),
                         finite_or_dash("{:.2f}", num(l["b"], "fuel_mj")),
                         finite_or_dash("{:.1f}", num(l["b"], "mass_kg"))});
  }
  md << "## Race laps and nominal allocations\n\n"
     << md_table({"line", "race laps", "rule", "from", "ΔE_f A [MJ]", "m A [kg]", "ΔE_f B [MJ]",
                  "m B [kg]"},
                 laps_rows)
     << "\n";
  return md.str();
}

std::string regenerate_command(const LinesValidationRequest& req, bool default_dir) {
  std::string c = "pitwall validate lines --car-a " + req.car_a + " --car-b " + req.car_b;
  if (req.regulations != LinesValidationRequest{}.regulations)
    c += " --regulations " + req.regulations;
  if (!default_dir) c += " --lines-dir " + req.lines_dir;
  if (!req.lines.empty()) {
    c += " --lines ";
    for (std::size_t i = 0; i < req.lines.size(); ++i) c += (i ? "," : "") + req.lines[i];
  }
  if (req.step_m != LinesValidationRequest{}.step_m)
    c += " --step-m " + finite_or_dash("{:g}", req.step_m);
  if (!req.out_file.empty()) c += " --out " + req.out_file;
  return c;
}

}  // namespace

fs::path default_lines_dir() {
  return shared_dir() / "tracks" / "racelines";
}

Report validate_lines(const LinesValidationRequest& req) {
  const auto& f = req.fields;
  const fs::path dir = req.lines_dir.empty() ? default_lines_dir() : fs::path(req.lines_dir);
  std::error_code ec;
  const bool default_dir = req.lines_dir.empty() || fs::equivalent(dir, default_lines_dir(), ec);
  const std::vector<Line> lines = find_lines(req, dir);
  // Unknown cars, rules and step fail here, before the first solve.
  const engine::Car car_a = resolve_car(req.car_a, f.car_a);
  const engine::Car car_b = resolve_car(req.car_b, f.car_b);
  const engine::Regulations rules = resolve_regulations(req.regulations, f.regulations);
  // The step and the budget are every lap's: the track sampling's and a solve's rows.
  auto limit_problems =
      engine::TrackSampling{req.step_m}.problems(member_namer(f.step_m, "step_m"));
  if (req.time_limit_s) {
    for (auto& p : engine::SolveBudget{*req.time_limit_s}.problems(
             member_namer(f.time_limit_s, "time_limit_s")))
      limit_problems.push_back(std::move(p));
  }
  if (!limit_problems.empty()) throw InputError(std::move(limit_problems));
  if (!req.out_file.empty()) {
    const fs::path parent = fs::absolute(fs::path(req.out_file)).parent_path();
    fs::create_directories(parent, ec);
    if (!fs::is_directory(parent)) {
      throw InputError(f.out, "cannot write '" + req.out_file + "': no folder " + parent.string(),
                       "a writable file");
    }
  }

  Runner run{req, 0, static_cast<int>(2 * lines.size())};
  json doc;
  doc["cars"] = {{"a", car_a.name}, {"b", car_b.name}};
  doc["regulations"] = rules.name;
  doc["lines_dir"] = dir.string();
  doc["step_m"] = req.step_m;
  doc["command"] = regenerate_command(req, default_dir);
  doc["lines"] = json::array();
  json failures = json::array();
  Table table{
      "lines",
      {"line", "length_km", "race_laps", "race_laps_basis", "race_km", "min_radius_m",
       "lap_time_a_s", "lap_time_b_s", "delta_lap_time_s", "top_speed_a_kph", "top_speed_b_kph",
       "dt_dmass_a_s_per_kg", "dt_dmass_b_s_per_kg", "dt_dfuel_a_s_per_mj", "dt_dfuel_b_s_per_mj",
       "status_a", "status_b", "solve_a_s", "solve_b_s"},
      {}};
  for (const auto& line : lines) {
    const engine::Track track = resolve_track(line.file.string(), req.step_m, f.lines_dir);
    json l{{"name", line.name},
           {"file", line.file.string()},
           {"length_m", track.length_m},
           {"race_laps", line.laps->laps},
           {"race_laps_basis", race_laps_basis_name(line.laps->basis)},
           {"race_laps_event", line.laps->event},
           {"race_distance_km", line.laps->laps * track.length_m / 1000.0},
           {"min_radius_m", number_or_null(min_radius_m(track))},
           {"note", line.laps->note}};
    l["a"] = run.lap(line, req.car_a, f.car_a);
    l["b"] = run.lap(line, req.car_b, f.car_b);
    l["delta_lap_time_s"] = number_or_null(num(l["b"], "lap_time_s") - num(l["a"], "lap_time_s"));
    for (const char* who : {"a", "b"}) {
      const json& lap = l[who];
      if (!lap["converged"].get<bool>()) {
        failures.push_back(line.name + " " + lap["car"].get<std::string>() + ": " +
                           lap["reason"].get<std::string>());
      }
    }
    const json &la = l["a"], &lb = l["b"];
    table.rows.push_back({l["name"], num(l, "length_m") / 1000.0, l["race_laps"],
                          l["race_laps_basis"], l["race_distance_km"], l["min_radius_m"],
                          la["lap_time_s"], lb["lap_time_s"], l["delta_lap_time_s"],
                          la["top_speed_kph"], lb["top_speed_kph"], la["dt_dmass_s_per_kg"],
                          lb["dt_dmass_s_per_kg"], la["dt_dfuel_s_per_mj"], lb["dt_dfuel_s_per_mj"],
                          la["status"], lb["status"], la["solve_time_s"], lb["solve_time_s"]});
    doc["lines"].push_back(std::move(l));
  }
  doc["failures"] = failures;

  Report report;
  json files = json::array();
  if (!req.out_file.empty()) {
    const std::string lines_dir_text =
        default_dir ? "`../shared/tracks/racelines` (TUMFTM racetrack-database, LGPL-3.0, read in "
                      "place)"
                    : "`" + dir.string() + "`";
    std::ofstream out(req.out_file, std::ios::binary | std::ios::trunc);
    if (out) out << markdown(req, doc, lines_dir_text);
    if (!out) throw InputError(f.out, "cannot write '" + req.out_file + "'", "a writable file");
    files.push_back(req.out_file);
    report.notes.push_back("wrote " + req.out_file);
  }
  doc["files"] = files;
  for (const auto& x : failures)
    report.notes.push_back("did not converge: " + x.get<std::string>());
  report.document = std::move(doc);
  table.name = "lines";
  table.brief = {"line",         "length_km",        "race_laps",       "lap_time_a_s",
                 "lap_time_b_s", "delta_lap_time_s", "top_speed_a_kph", "top_speed_b_kph",
                 "status_a",     "status_b"};
  report.tables.push_back(std::move(table));
  return report;
}

std::vector<std::string> lines_failures(const Report& report) {
  std::vector<std::string> out;
  for (const auto& x : report.document.value("failures", json::array()))
    out.push_back(x.get<std::string>());
  return out;
}

}  // namespace pitwall::api
