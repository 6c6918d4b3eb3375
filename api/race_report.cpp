#include "api/race_report.hpp"

#include <fmt/format.h>
#include <cmath>

#include "api/race_use_cases.hpp"
#include "api/table_view.hpp"

namespace pitwall::api {

using nlohmann::json;

namespace {
constexpr double kMj = 1e-6;
}  // namespace

json finite_or_null(double x) {
  return std::isfinite(x) ? json(x) : json();
}

json plan_lap_json(const engine::PlanLap& l) {
  return {{"lap", l.lap},
          {"kind", engine::lap_kind_name(l.kind)},
          {"fuel_mj", l.fuel_j * kMj},
          {"battery_mj", l.battery_delta_j * kMj},
          {"battery_start_mj", l.battery_j * kMj},
          {"fuel_used_start_mj", l.fuel_used_j * kMj},
          {"mass_kg", l.mass_kg},
          {"fuel_kg", l.fuel_mass_kg},
          {"lap_time_s", finite_or_null(l.lap_time_s)},
          {"nominal_s", finite_or_null(l.nominal_s)},
          {"battery_correction_s", finite_or_null(l.battery_correction_s)},
          {"forced", l.forced},
          {"in_range", l.in_range}};
}

json plan_json(const engine::RacePlan& p) {
  json laps = json::array();
  for (const auto& l : p.laps) laps.push_back(plan_lap_json(l));
  return {{"race_time_s", finite_or_null(p.race_time_s)},
          {"fuel_mj", p.fuel_energy_j * kMj},
          {"fuel_used_end_mj", p.final_fuel_used_j * kMj},
          {"battery_end_mj", p.final_battery_j * kMj},
          {"mass_end_kg", p.final_mass_kg},
          {"fuel_left_kg", p.fuel_left_kg},
          {"warnings", p.warnings},
          {"laps", laps}};
}

json solution_json(const engine::RaceSolution& s) {
  json out = plan_json(s.plan);
  const auto& d = s.diagnostics;
  out["ok"] = s.ok();
  out["status"] = engine::race_status_name(s.status);
  out["reason"] = s.reason;
  out["binding_constraint"] = s.binding_constraint;
  out["binding_lap"] = s.binding_lap;
  out["minimum_fuel_load_kg"] = finite_or_null(s.minimum_fuel_load_kg);
  out["diagnostics"] = {{"iterations", d.iterations},
                        {"wall_time_s", d.wall_time_s},
                        {"ipopt_time_s", d.ipopt_time_s},
                        {"variables", d.variables},
                        {"constraints", d.constraints},
                        {"warm_started", d.warm_started},
                        {"objective_s", d.objective_s},
                        {"dual_infeasibility", d.dual_infeasibility},
                        {"constraint_violation", d.constraint_violation},
                        {"complementarity", d.complementarity},
                        {"epigraph_gap_s", d.epigraph_gap_s},
                        // The solve in one line, for a person reading the tables.
                        {"summary", std::string(engine::race_status_name(s.status)) + ", " +
                                        std::to_string(d.iterations) + " iterations, " +
                                        fmt::format("{:.1f}", d.wall_time_s * 1e3) + " ms"}};
  if (!s.ok()) out["race_time_s"] = nullptr;  // never a time for a plan that is not one
  return out;
}

json comparison_json(const engine::RacePlan& x, const engine::PlanComparison& c) {
  json laps = json::array();
  for (std::size_t i = 0; i < x.laps.size(); ++i) {
    laps.push_back({{"lap", x.laps[i].lap},
                    {"fuel_diff_mj", c.fuel_diff_j[i] * kMj},
                    {"battery_diff_mj", c.battery_delta_diff_j[i] * kMj},
                    {"battery_start_diff_mj", c.battery_diff_j[i] * kMj},
                    {"mass_diff_kg", c.mass_diff_kg[i]},
                    {"lap_time_diff_s", c.lap_time_diff_s[i]},
                    {"race_time_diff_s", c.race_time_diff_s[i + 1]}});
  }
  return {{"total_s", c.total_s}, {"laps", laps}};
}

json events_json(const engine::RaceEvents& e, const char* forced_key) {
  json pits = json::array(), scs = json::array(), overtakes = json::array(), forced = json::array();
  for (const auto& p : e.pit_stops) pits.push_back({{"in_lap", p.in_lap}});
  for (const auto& s : e.safety_cars)
    scs.push_back({{"first_lap", s.first_lap}, {"last_lap", s.last_lap}});
  for (const auto& o : e.overtakes)
    overtakes.push_back({{"first_lap", o.first_lap}, {"last_lap", o.last_lap}});
  for (const auto& f : e.forced) {
    json item{{"lap", f.lap}};
    item["fuel_mj"] = f.fuel_j ? json(*f.fuel_j * kMj) : json();
    item["battery_mj"] = f.battery_delta_j ? json(*f.battery_delta_j * kMj) : json();
    forced.push_back(item);
  }
  return {
      {"pit_stops", pits}, {"safety_cars", scs}, {"overtakes", overtakes}, {forced_key, forced}};
}

std::string solution_failure(const std::string& what, const engine::RaceSolution& s) {
  if (s.ok()) return {};
  std::string out = what + ": " + engine::race_status_name(s.status);
  if (!s.binding_constraint.empty()) out += ": binding constraint " + s.binding_constraint;
  if (!s.reason.empty()) out += ": " + s.reason;
  return out;
}

Table plan_table(const std::string& title, const json& document, const std::string& plan_pointer) {
  const std::string lap = plan_pointer + "/laps/{i}/";
  Table t = array_view(title, document, plan_pointer + "/laps",
                       {{"lap", at(lap + "lap")},
                        {"kind", at(lap + "kind")},
                        {"fuel_mj", at(lap + "fuel_mj")},
                        {"battery_mj", at(lap + "battery_mj")},
                        {"battery_start_mj", at(lap + "battery_start_mj")},
                        {"mass_kg", at(lap + "mass_kg")},
                        {"lap_time_s", at(lap + "lap_time_s")}});
  t.name = "plan";
  return t;
}

void add_race_notes(const ResolvedRace& race, Report& report) {
  for (const auto& m : race.maps) {
    report.notes.push_back(std::string(engine::lap_kind_name(m.kind)) + " map: " +
                           (m.stored.path.empty() ? m.stored.id : m.stored.path.string()));
  }
  for (const auto& n : race.notes) report.notes.push_back(n);
  report.notes.push_back("fuel load " + fmt::format("{:.2f}", race.setup.fuel_load_kg) + " kg (" +
                         race.fuel_load_source + ")");
}

void write_plot(const svg::Chart& chart, const std::string& file, const std::string& field,
                Report& report) {
  if (file.empty()) return;
  svg::write_svg_file(chart, file, field);
  report.document["plot_file"] = file;
  report.notes.push_back("wrote " + file);
}

std::string race_failure(const Report& report) {
  const auto& d = report.document;
  if (!d.is_object()) return "no report";
  if (d.contains("failure") && d["failure"].is_string()) return d["failure"].get<std::string>();
  return {};
}

}  // namespace pitwall::api
