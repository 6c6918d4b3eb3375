#pragma once
// The "lap" use case: one flying lap of a track with a car under a regulation set (pitwall lap
// and the server's lap endpoint). Two methods:
//   nlp (default): the minimum-lap-time problem (Duhr et al. 2023, Problem 2, engine/lap) at the
//        lap's fuel allocation Delta E_f, battery allocation Delta E_b, mass m and initial battery
//        energy E_b,init; each omitted parameter takes its nominal value (nominal_lap below).
//   qss: full power, unlimited energy (engine/qss), the fast baseline.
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
//     grip_braking}   (per node, n = track.samples; the lap closes at s = length_m),
//   compare {parameters, the same summary keys, delta_lap_time_s, trajectory}   (with a compare
//     lap), plot_file (with a plot), notes [..]
// Tables: "summary" (quantity, lap[, compare]) and "corners"; "trajectory" on request.
//
// Report document, qss: method, track, car, regulations, mass_kg, lap_time_s, top_speed_mps,
//   top_speed_kph, average_speed_kph, fuel_mj, fuel_kg, es_to_k_mj, k_to_es_mj, mgu_h_mj,
//   battery_delta_mj, limits {...}, corners, trajectory {s_m, v_mps, t_s, p_f_w, p_k_w, p_h_w,
//   p_brake_w}, notes.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/lap_plot.hpp"
#include "api/report.hpp"
#include "api/track_io.hpp"
#include "engine/analysis/lap_analysis.hpp"
#include "engine/lap/lap_problem.hpp"
#include "engine/lap/lap_solution.hpp"
#include "engine/model/car.hpp"
#include "engine/model/nominal_lap.hpp"
#include "engine/model/regulations.hpp"

namespace pitwall::api {

// ---- Nominal lap parameters: the paper's §V nominal allocation (engine/model/nominal_lap.hpp),
// at the track's race laps (track data, api/track_io.hpp).
using engine::nominal_lap;
using engine::NominalLap;

// ---- The request.

// How each input is named in errors: flags for the CLI, JSON paths for a request body.
struct LapRequestFields {
  std::string track = "track";
  std::string car = "car";
  std::string regulations = "regulations";
  std::string method = "method";
  std::string step_m = "step_m";
  std::string mass_kg = "mass_kg";
  std::string fuel_mj = "fuel_mj";
  std::string battery_mj = "battery_mj";
  std::string battery_init_mj = "battery_init_mj";
  std::string variant = "variant";
  std::string laps = "laps";
  std::string time_limit_s = "time_limit_s";
  std::string compare_fuel_mj = "compare.fuel_mj";
  std::string compare_battery_mj = "compare.battery_mj";
  std::string compare_mass_kg = "compare.mass_kg";
  std::string plot = "plot";
};

// A lap's parameters; each omitted one takes the nominal value (for a compare lap: the main
// lap's value).
struct LapParameters {
  std::optional<double> fuel_mj;          // Delta E_f
  std::optional<double> battery_mj;       // Delta E_b, > 0 charges the store
  std::optional<double> mass_kg;          // car, driver and fuel
  std::optional<double> battery_init_mj;  // E_b,init (matters with battery path bounds)
  bool fuel_free = false;                 // no Delta E_f: the free-fuel lap (fuel_mj unset)
};

struct LapRequest {
  std::string track;  // built-in name (data/tracks) or a track / racing-line file
  std::string car = "f1-2021";
  std::string regulations = "f1-2014-2021";
  std::string method = "nlp";  // nlp | qss
  double step_m = 5.0;         // sample spacing along the racing line
  // The lap's parameters (nlp: all four; qss: mass only); omitted: nominal (nominal_lap).
  std::optional<double> fuel_mj;  // Delta E_f
  // The free-fuel lap ("fuel_mj": "free", --fuel-mj free; fuel_mj unset): (36) dropped, only
  // the fuel-flow limit (27) bounds the fuel, and the lap burns what makes it fastest.
  bool fuel_free = false;
  std::optional<double> battery_mj;       // Delta E_b, > 0 charges the store
  std::optional<double> mass_kg;          // car, driver and fuel
  std::optional<double> battery_init_mj;  // E_b,init (matters with battery path bounds)
  std::string variant = "nominal";     // nominal | bounds | in-lap | out-lap | in-lap-bounds | ...
  std::optional<int> laps;             // race laps for the nominal fuel; default the track's
  std::optional<double> time_limit_s;  // solver wall-clock limit per solve (default 30 s)
  // A second lap to compare with (Fig. 5's two scenarios): omitted parameters are the main
  // lap's. Adds the "compare" column, document member and the accumulated time difference.
  std::optional<LapParameters> compare;
  std::string plot_file;  // nlp: write the Fig. 5 plot (SVG) here; empty: none (not from JSON)
  bool trajectory_table = false;  // add the per-node table to the report's tables
  // Inline documents (a request body may carry a whole car or rule set): used instead of the
  // names above when present.
  std::optional<engine::Car> car_inline;
  std::optional<engine::Regulations> regulations_inline;
  LapRequestFields fields;
};

inline constexpr double kStepMinM = 0.5;
inline constexpr double kStepMaxM = 50.0;
inline constexpr double kFuelMaxMj = 500.0;  // per lap; a full-flow F1 lap burns about 100
// The value of fuel_mj (and --fuel-mj) that asks for the free-fuel lap, and what the table
// shows for its allocation.
inline constexpr const char* kFreeFuel = "free";
inline constexpr const char* kFreeFuelLabel = "free (flow limit only)";
inline constexpr int kLapsMax = 200;
inline constexpr double kTimeLimitMaxS = 3600.0;

// The request resolved into solver inputs (for the nlp method). Throws engine::InputError
// naming the request's fields for bad input.
struct ResolvedLap {
  engine::LapProblem problem;
  std::optional<engine::LapProblem> compare;
  engine::LapOptions options;
  NominalLap nominal;
  nlohmann::json parameters;  // {fuel_mj, battery_mj, mass_kg, battery_init_mj, sources}
  nlohmann::json compare_parameters;
  std::vector<std::string> notes;  // where the parameters came from
};
ResolvedLap resolve_lap(const LapRequest& request);

// Runs the request. Bad input throws engine::InputError naming the request's fields. A solve
// that does not converge is not an exception: the report's document has "converged": false
// with "status" and "reason" (the CLI exits 1); lap_failure() reads that back.
Report run_lap(const LapRequest& request);
// Empty when the report's laps converged; otherwise "<status>: <reason>" of the first failed.
std::string lap_failure(const Report& report);

// A request body: {"track": "bahrain", "car": "f1-2021" | {car document},
// "regulations": name | {regulations document}, "method": "nlp" | "qss", "step_m": 5,
// "fuel_mj": 80 | "free" | null, "battery_mj": 0 | null, "mass_kg": 807 | null,
// "battery_init_mj": 2 | null, "variant": "nominal", "laps": 57 | null,
// "time_limit_s": 30 | null, "compare": {"fuel_mj" (also "free"), "battery_mj", "mass_kg"} | null,
// "trajectory_table": false}; only "track" is required. Unknown fields, wrong types and
// out-of-range values are InputErrors naming "<source>: <field>".
LapRequest lap_request_from_json(const nlohmann::json& body, const std::string& source);

// Corner and braking zones and lift and coast: engine/analysis/lap_analysis.hpp (lap_validation
// reads lift_and_coast_m through these names).
using engine::corner_or_braking_mask;
using engine::lift_and_coast_m;

// The per-node trajectory as JSON (SI units, keys as in the report document).
nlohmann::json trajectory_to_json(const engine::LapTrajectory& trajectory);

}  // namespace pitwall::api
