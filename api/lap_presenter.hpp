#pragma once
// The lap report (api/report.hpp) from the lap use case's typed result (api/lap_result.hpp):
// the document is built once, and every table is a view of it (api/table_view.hpp), each cell
// the document's value at a JSON pointer or a label, so the tables, the CSV and the JSON answer
// cannot disagree.
//
// Report document, nlp (keys carry units; SI in trajectories, MJ / kW in summaries):
//   method, track {name, length_m, step_m, samples}, car, regulations, variant,
//   parameters {fuel_mj (a number, or "free" for the free-fuel lap), battery_mj, mass_kg,
//     battery_init_mj, sources {each: "nominal" or "requested"}}, nominal {race_laps, race_fuel_kg,
//     fuel_mj, battery_mj, mass_kg, battery_init_mj},
//   converged, status, reason, warnings, lap_time_s (null unless converged),
//   top_speed_kph, average_speed_kph, lift_and_coast_m (engine::lift_and_coast_m),
//   energy {fuel_mj, fuel_kg, es_to_k_mj, k_to_es_mj, mgu_h_mj, aux_mj, battery_delta_mj},
//   sensitivities {dt_dfuel_s_per_mj (null for the free-fuel lap), dt_dbattery_s_per_mj,
//     dt_dmass_s_per_kg} | null,
//   diagnostics {iterations, wall_time_s, ipopt_time_s, evaluation_time_s, variables,
//     constraints, warm_started, max_constraint_violation, complementarity_max_w,
//     mgu_k_split_max_w, penalty_s, fuel_residual_j (null for the free-fuel lap),
//     battery_residual_j, max_grip_usage},
//   corners [{number, s_m, v_mps, v_kph}]   (engine::lap_corners),
//   trajectory {s_m, t_s, v_mps, p_f_w, p_e_w, p_k_w, p_h_w, p_b_w, e_f_j, e_b_j,
//     p_brake_front_w, p_brake_rear_w, r_wg, brake_balance_slack_w, grip_traction,
//     grip_braking}   (per node, n = track.samples; the lap closes at s = length_m); with the
//     trajectory table also, in the table's units, v_kph, p_f_kw, p_e_kw, p_k_kw, p_h_kw, p_b_kw,
//     e_f_mj, e_b_mj, p_brake_front_kw, p_brake_rear_kw,
//   compare {parameters, the same summary keys, delta_lap_time_s, trajectory}   (with a compare
//     lap), plot_file (with a plot; null when none was written), notes [..]
// Tables: "summary" (quantity, lap[, compare]) and "corners"; "trajectory" on request.
//
// Report document, qss: method, track, car, regulations, mass_kg, lap_time_s, top_speed_mps,
//   top_speed_kph, min_corner_speed_kph (null without a corner), average_speed_kph, fuel_mj,
//   fuel_kg, es_to_k_mj, k_to_es_mj, mgu_h_mj, battery_delta_mj, limits {fuel_power_max_w,
//   engine_power_max_w, mgu_k_harvest_max_w, r_wg}, corners, trajectory {s_m, v_mps, t_s, p_f_w,
//   p_k_w, p_h_w, p_brake_w; with the trajectory table also v_kph}, notes.
// Tables: "summary" (quantity, value), "corners"; "trajectory" on request.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/lap_result.hpp"
#include "api/report.hpp"
#include "api/table_view.hpp"
#include "engine/lap/lap_solution.hpp"

namespace pitwall::api {

nlohmann::json lap_document(const LapResult& result);

// A table as the document's cells: a label or a JSON pointer per cell ("{i}": the row's index).
struct LapTableView {
  std::string title;
  std::vector<std::string> columns;
  std::vector<std::vector<Cell>> rows;
  std::string name = {};  // Table::name
};
// The tables of a lap document (nlp or qss), the trajectory's with `trajectory_table`.
std::vector<LapTableView> lap_table_views(const nlohmann::json& document, bool trajectory_table);

// The document, its tables (rows_view of each view) and the notes.
Report present_lap(const LapResult& result);

// The per-node trajectory as JSON (SI units, keys as in the report document).
nlohmann::json trajectory_to_json(const engine::LapTrajectory& trajectory);

}  // namespace pitwall::api
