#include "api/lap_presenter.hpp"

#include <cstddef>
#include <utility>

#include "api/lap_json.hpp"

namespace pitwall::api {
namespace {

using nlohmann::json;

constexpr double kMjPerJ = 1e-6;
constexpr double kKphPerMps = 3.6;
constexpr double kKwPerW = 1e-3;

json number_or_null(const std::optional<double>& x) {
  return x ? json(*x) : json(nullptr);
}

json track_json(const engine::Track& track) {
  return {{"name", track.name},
          {"length_m", track.length_m},
          {"step_m", track.step_m},
          {"samples", track.size()}};
}

std::vector<double> scaled(const std::vector<double>& values, double factor) {
  std::vector<double> out;
  out.reserve(values.size());
  for (const double v : values) out.push_back(v * factor);
  return out;
}

// ---- Documents.

json qss_document(const QssLapResult& q, const LapResult& result) {
  const engine::QssResult& r = q.qss;
  const engine::Track& track = q.track;
  json corners = json::array();
  for (std::size_t i = 0; i < r.apexes.size(); ++i) {
    const auto& a = r.apexes[i];
    corners.push_back(
        {{"number", i + 1}, {"s_m", a.s_m}, {"v_mps", a.v_mps}, {"v_kph", a.v_mps * kKphPerMps}});
  }
  json d;
  d["method"] = result.method;
  d["track"] = track_json(track);
  d["car"] = q.car.name;
  d["regulations"] = q.rules.name;
  d["mass_kg"] = q.mass_kg;
  d["lap_time_s"] = r.lap_time_s;
  d["top_speed_mps"] = r.top_speed_mps;
  d["top_speed_kph"] = r.top_speed_mps * kKphPerMps;
  d["min_corner_speed_kph"] =
      q.min_corner_speed_mps ? json(*q.min_corner_speed_mps * kKphPerMps) : json(nullptr);
  d["average_speed_kph"] = track.length_m / r.lap_time_s * kKphPerMps;
  d["fuel_mj"] = r.fuel_j * kMjPerJ;
  d["fuel_kg"] = q.fuel_kg;
  d["es_to_k_mj"] = r.es_to_k_j * kMjPerJ;
  d["k_to_es_mj"] = r.k_to_es_j * kMjPerJ;
  d["mgu_h_mj"] = r.mgu_h_j * kMjPerJ;
  d["battery_delta_mj"] = r.battery_delta_j * kMjPerJ;
  d["limits"] = {{"fuel_power_max_w", r.fuel_power_max_w},
                 {"engine_power_max_w", r.engine_power_max_w},
                 {"mgu_k_harvest_max_w", r.mgu_k_harvest_max_w},
                 {"r_wg", r.r_wg}};
  d["corners"] = corners;
  d["trajectory"] = {{"s_m", track.s_m},        {"v_mps", r.v_mps}, {"t_s", r.t_s},
                     {"p_f_w", r.p_f_w},        {"p_k_w", r.p_k_w}, {"p_h_w", r.p_h_w},
                     {"p_brake_w", r.p_brake_w}};
  if (result.trajectory_table) d["trajectory"]["v_kph"] = scaled(r.v_mps, kKphPerMps);
  d["notes"] = result.notes;
  return d;
}

// One lap's summary keys (the document's top level, or its compare member).
json summary_json(const SolvedLap& lap) {
  const engine::LapSolution& s = lap.solution;
  json out = lap_summary_to_json(s);
  out["converged"] = s.converged();
  out["energy"]["fuel_kg"] = lap.fuel_kg;
  out["diagnostics"]["mgu_k_split_max_w"] = s.diagnostics.mgu_k_split_max_w;
  out["diagnostics"]["penalty_s"] = s.diagnostics.penalty_s;
  out["top_speed_kph"] = number_or_null(lap.top_speed_kph);
  out["average_speed_kph"] = number_or_null(lap.average_speed_kph);
  out["lift_and_coast_m"] = number_or_null(lap.lift_and_coast_m);
  out["full_power_m"] = number_or_null(lap.full_power_m);
  out["full_power_harvest_m"] = number_or_null(lap.full_power_harvest_m);
  return out;
}

// The trajectory in the trajectory table's units (kW, MJ, km/h), beside the SI one.
void add_table_units(const engine::LapTrajectory& t, json& trajectory) {
  trajectory["v_kph"] = scaled(t.v_mps, kKphPerMps);
  trajectory["p_f_kw"] = scaled(t.p_f_w, kKwPerW);
  trajectory["p_e_kw"] = scaled(t.p_e_w, kKwPerW);
  trajectory["p_k_kw"] = scaled(t.p_k_w, kKwPerW);
  trajectory["p_h_kw"] = scaled(t.p_h_w, kKwPerW);
  trajectory["p_b_kw"] = scaled(t.p_b_w, kKwPerW);
  trajectory["e_f_mj"] = scaled(t.e_f_j, kMjPerJ);
  trajectory["e_b_mj"] = scaled(t.e_b_j, kMjPerJ);
  trajectory["p_brake_front_kw"] = scaled(t.p_brake_front_w, kKwPerW);
  trajectory["p_brake_rear_kw"] = scaled(t.p_brake_rear_w, kKwPerW);
}

json nlp_document(const NlpLapResult& r, const LapResult& result) {
  const ResolvedLap& lap = r.resolved;
  const engine::LapProblem& p = lap.problem;
  json d = summary_json(r.lap);
  d["method"] = "nlp";
  d["track"] = track_json(p.track);
  d["car"] = p.car.name;
  d["regulations"] = p.rules.name;
  d["variant"] = variant_name(p.variant);
  d["parameters"] = lap.parameters;
  const NominalLap& nom = lap.nominal;
  const bool nominal_known = nom.race_laps > 0;
  d["nominal"] = {{"race_laps", nominal_known ? json(nom.race_laps) : json(nullptr)},
                  {"race_fuel_kg", nom.race_fuel_kg},
                  {"fuel_mj", nominal_known ? json(nom.fuel_j * kMjPerJ) : json(nullptr)},
                  {"battery_mj", nom.battery_delta_j * kMjPerJ},
                  {"mass_kg", nom.mass_kg},
                  {"battery_init_mj", nom.battery_init_j * kMjPerJ}};
  json corners = json::array();
  for (std::size_t k = 0; k < r.corners.size(); ++k) {
    const double s = r.corners[k].s_m;
    const double v = r.corners[k].v_mps;
    corners.push_back({{"number", k + 1}, {"s_m", s}, {"v_mps", v}, {"v_kph", v * kKphPerMps}});
  }
  d["corners"] = corners;
  d["trajectory"] = trajectory_to_json(r.lap.solution.trajectory);
  if (result.trajectory_table) add_table_units(r.lap.solution.trajectory, d["trajectory"]);
  if (r.compare) {
    json c = summary_json(*r.compare);
    c["parameters"] = lap.compare_parameters;
    const engine::LapSolution& main = r.lap.solution;
    const engine::LapSolution& other = r.compare->solution;
    c["delta_lap_time_s"] = main.converged() && other.converged()
                                ? json(other.lap_time_s - main.lap_time_s)
                                : json(nullptr);
    c["trajectory"] = trajectory_to_json(other.trajectory);
    d["compare"] = c;
  }
  if (result.plot) d["plot_file"] = result.plot->written ? json(result.plot->file) : json(nullptr);
  d["notes"] = result.notes;
  return d;
}

// ---- Tables.

std::string text_at(const json& document, const char* pointer) {
  const json::json_pointer at(pointer);
  return document.contains(at) && document.at(at).is_string() ? document.at(at).get<std::string>()
                                                              : std::string();
}

// `n` rows of the same cells: a per-row table ("{i}" in the pointers).
std::vector<std::vector<Cell>> per_row(const std::vector<Cell>& cells, std::size_t n) {
  return std::vector<std::vector<Cell>>(n, cells);
}

std::size_t array_size(const json& document, const char* pointer) {
  const json::json_pointer at(pointer);
  return document.contains(at) && document.at(at).is_array() ? document.at(at).size() : 0;
}

LapTableView corners_view(const json& d) {
  return {"corners",
          {"corner", "s_m", "v_kph", "v_mps"},
          per_row({at("/corners/{i}/number"), at("/corners/{i}/s_m"), at("/corners/{i}/v_kph"),
                   at("/corners/{i}/v_mps")},
                  array_size(d, "/corners")),
          "corners"};
}

// Row label, then the pointer below a lap's summary ("" or "/compare").
const std::pair<const char*, const char*> kNlpSummaryRows[] = {
    {"lap_time_s", "/lap_time_s"},
    {"status", "/status"},
    {"iterations", "/diagnostics/iterations"},
    {"wall_time_s", "/diagnostics/wall_time_s"},
    {"evaluation_time_s", "/diagnostics/evaluation_time_s"},
    {"fuel_allocation_mj", "/parameters/fuel_mj"},
    {"battery_allocation_mj", "/parameters/battery_mj"},
    {"mass_kg", "/parameters/mass_kg"},
    {"battery_init_mj", "/parameters/battery_init_mj"},
    {"overtake", "/parameters/overtake"},
    {"fuel_used_mj", "/energy/fuel_mj"},
    {"fuel_used_kg", "/energy/fuel_kg"},
    {"es_to_k_mj", "/energy/es_to_k_mj"},
    {"k_to_es_mj", "/energy/k_to_es_mj"},
    {"mgu_h_mj", "/energy/mgu_h_mj"},
    {"battery_delta_mj", "/energy/battery_delta_mj"},
    {"dt_dfuel_s_per_mj", "/sensitivities/dt_dfuel_s_per_mj"},
    {"dt_dbattery_s_per_mj", "/sensitivities/dt_dbattery_s_per_mj"},
    {"dt_dmass_s_per_kg", "/sensitivities/dt_dmass_s_per_kg"},
    {"top_speed_kph", "/top_speed_kph"},
    {"lift_and_coast_m", "/lift_and_coast_m"},
    {"full_power_m", "/full_power_m"},
    {"full_power_harvest_m", "/full_power_harvest_m"},
    {"fuel_residual_j", "/diagnostics/fuel_residual_j"},
    {"battery_residual_j", "/diagnostics/battery_residual_j"},
    {"max_constraint_violation", "/diagnostics/max_constraint_violation"},
    {"complementarity_max_w", "/diagnostics/complementarity_max_w"},
    {"max_grip_usage", "/diagnostics/max_grip_usage"},
};

// A lap's summary cell; the free-fuel lap's allocation is a label (the document says "free").
Cell summary_cell(const json& d, const std::string& lap, const std::string& pointer) {
  const std::string where = lap + pointer;
  if (pointer == "/parameters/fuel_mj" && d.contains(json::json_pointer(where)) &&
      d.at(json::json_pointer(where)) == kFreeFuel)
    return text(kFreeFuelLabel);
  return at(where);
}

std::vector<LapTableView> nlp_views(const json& d, bool trajectory_table) {
  const bool compare = d.contains("compare");
  LapTableView summary{"summary: " + text_at(d, "/track/name") + ", " + text_at(d, "/car") + ", " +
                           text_at(d, "/regulations") + " (nlp, " + text_at(d, "/variant") + ")",
                       {"quantity", compare ? "lap" : "value"},
                       {},
                       "summary"};
  if (compare) summary.columns.push_back("compare");
  for (const auto& [label, pointer] : kNlpSummaryRows) {
    std::vector<Cell> row{text(label), summary_cell(d, "", pointer)};
    if (compare) row.push_back(summary_cell(d, "/compare", pointer));
    summary.rows.push_back(std::move(row));
  }
  if (compare)
    summary.rows.push_back(
        {text("delta_lap_time_s"), text(nullptr), at("/compare/delta_lap_time_s")});
  std::vector<LapTableView> views{std::move(summary), corners_view(d)};
  if (trajectory_table) {
    const char* const columns[] = {
        "s_m",    "t_s",           "v_kph",       "p_f_kw", "p_e_kw",           "p_k_kw",
        "p_h_kw", "p_b_kw",        "e_f_mj",      "e_b_mj", "p_brake_front_kw", "p_brake_rear_kw",
        "r_wg",   "grip_traction", "grip_braking"};
    LapTableView t{"trajectory", {}, {}, "trajectory"};
    std::vector<Cell> cells;
    for (const char* c : columns) {
      t.columns.emplace_back(c);
      cells.push_back(at("/trajectory/" + std::string(c) + "/{i}"));
    }
    t.rows = per_row(cells, array_size(d, "/trajectory/s_m"));
    views.push_back(std::move(t));
  }
  return views;
}

std::vector<LapTableView> qss_views(const json& d, bool trajectory_table) {
  LapTableView summary{"summary: " + text_at(d, "/track/name") + ", " + text_at(d, "/car") + ", " +
                           text_at(d, "/regulations") + " (" + text_at(d, "/method") + ")",
                       {"quantity", "value"},
                       {},
                       "summary"};
  const std::pair<const char*, const char*> rows[] = {
      {"lap_time_s", "/lap_time_s"},
      {"top_speed_kph", "/top_speed_kph"},
      {"min_corner_speed_kph", "/min_corner_speed_kph"},
      {"average_speed_kph", "/average_speed_kph"},
      {"mass_kg", "/mass_kg"},
      {"fuel_kg", "/fuel_kg"},
      {"fuel_mj", "/fuel_mj"},
      {"es_to_k_mj", "/es_to_k_mj"},
      {"k_to_es_mj", "/k_to_es_mj"},
      {"mgu_h_mj", "/mgu_h_mj"},
      {"battery_delta_mj", "/battery_delta_mj"},
      {"track_length_m", "/track/length_m"},
  };
  for (const auto& [label, pointer] : rows) summary.rows.push_back({text(label), at(pointer)});
  std::vector<LapTableView> views{std::move(summary), corners_view(d)};
  if (trajectory_table) {
    LapTableView t{"trajectory",
                   {"s_m", "v_kph", "t_s", "p_f_w", "p_k_w", "p_h_w", "p_brake_w"},
                   {},
                   "trajectory"};
    std::vector<Cell> cells;
    for (const auto& c : t.columns) cells.push_back(at("/trajectory/" + c + "/{i}"));
    t.rows = per_row(cells, array_size(d, "/trajectory/s_m"));
    views.push_back(std::move(t));
  }
  return views;
}

}  // namespace

json lap_document(const LapResult& result) {
  if (result.nlp) return nlp_document(*result.nlp, result);
  return qss_document(*result.qss, result);
}

std::vector<LapTableView> lap_table_views(const json& document, bool trajectory_table) {
  if (document.value("method", std::string()) == "nlp")
    return nlp_views(document, trajectory_table);
  return qss_views(document, trajectory_table);
}

Report present_lap(const LapResult& result) {
  Report report;
  report.document = lap_document(result);
  for (const auto& v : lap_table_views(report.document, result.trajectory_table)) {
    report.tables.push_back(rows_view(v.title, report.document, v.columns, v.rows));
    report.tables.back().name = v.name;
  }
  report.notes = result.notes;
  return report;
}

json trajectory_to_json(const engine::LapTrajectory& t) {
  return {{"s_m", t.s_m},
          {"t_s", t.t_s},
          {"v_mps", t.v_mps},
          {"p_f_w", t.p_f_w},
          {"p_e_w", t.p_e_w},
          {"p_k_w", t.p_k_w},
          {"p_h_w", t.p_h_w},
          {"p_b_w", t.p_b_w},
          {"e_f_j", t.e_f_j},
          {"e_b_j", t.e_b_j},
          {"p_brake_front_w", t.p_brake_front_w},
          {"p_brake_rear_w", t.p_brake_rear_w},
          {"r_wg", t.r_wg},
          {"brake_balance_slack_w", t.brake_balance_slack_w},
          {"grip_traction", t.grip_traction},
          {"grip_braking", t.grip_braking}};
}

}  // namespace pitwall::api
