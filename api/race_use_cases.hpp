#pragma once
// The race strategy use cases, called by `pitwall plan | sweep | mpc step |
// mpc simulate` and by the server: typed requests, their JSON request bodies (strict:
// unknown fields, wrong types and values out of range are InputErrors naming the field), and
// two functions each: compute_* returns the typed result (api/race_results.hpp), and the
// Report function presents it (api/race_presenters.hpp: one document, the tables views of it).
// The computation is engine/race (docs/race.md); maps, car and rules come from
// api/race_setup.hpp; post-evaluation from api/post_evaluation.hpp.
//
// Report documents (keys carry units; energies in MJ, masses in kg, times in s):
//   plan:     header (track, car, regulations, laps, fuel_load_kg, battery_init_mj, maps, ...),
//             pit_laps, optimal {status, race_time_s, laps [plan lap], totals, diagnostics
//             {..., summary}}, heuristic {race_time_s, laps, totals}, gain_s (heuristic -
//             optimal), comparison {laps [{lap, fuel_diff_mj, battery_diff_mj,
//             battery_start_diff_mj, mass_diff_kg, lap_time_diff_s, race_time_diff_s}], total_s,
//             totals {race_time_diff_s, fuel_diff_mj, fuel_left_diff_kg, battery_end_diff_mj,
//             mass_end_diff_kg}}  (Δ := heuristic - optimal, Fig. 12), post_evaluation
//             {optimal, heuristic, gain_s} | absent, plot_file.
//     A plan lap: {lap, kind, fuel_mj, battery_mj, battery_start_mj, fuel_used_start_mj,
//             mass_kg, fuel_kg, lap_time_s, nominal_s, battery_correction_s, forced, in_range}.
//   sweep:    header, points [{fuel_load_kg, status, race_time_s, vs_optimum_s,
//             vs_optimum_pct, iterations}], refinement, solves, minimum_fuel_load_kg,
//             maximum_fuel_load_kg (the exact range that finishes), optimal_fuel_load_kg,
//             optimal_race_time_s, optimum_at_edge, warnings, plot_file.
//   mpc step: header, lap, measured {fuel_used_mj, battery_mj}, events, status, targets
//             {fuel_mj, battery_mj, fuel_kg}, plan {race_time_s, laps [plan lap], diagnostics}.
//   simulate: header, scenario, completed, failure, mpc {race_time_s, laps}, non_causal
//             {race_time_s, laps, status}, race_time_difference_s (MPC - non-causal), steps
//             [{lap, status, mpc_fuel_mj, mpc_battery_mj, applied_fuel_mj, applied_battery_mj,
//             overridden, iterations, wall_time_s, update_ms, planned_race_time_s}], comparison
//             (Δ := non-causal - MPC, Fig. 14), max_update_s, mean_update_s, max_update_ms,
//             mean_update_ms, post_evaluation, plot_file.
// A solve that fails is not an exception: the document holds "ok": false and "failure" (the
// status and, when infeasible, the binding constraint); race_failure() reads it back (the CLI
// exits 1). A fuel load too small to finish a plan is bad input (InputError naming the fuel
// load and the least fuel that finishes); in a sweep it is a point of the curve. compute_*
// throws the same InputErrors, so a caller of a typed result sees what the Report's caller sees.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/race_results.hpp"
#include "api/race_setup.hpp"
#include "api/report.hpp"
#include "engine/race/race_events.hpp"
#include "engine/race/race_simulator.hpp"

namespace pitwall::api {

// Post-evaluation with the lap solver in worker processes (api/post_evaluation.hpp).
struct PostEvalOptions {
  bool enabled = false;
  std::vector<std::string> worker_command;  // {"/path/pitwall", "worker"}; required if enabled
  std::size_t workers = 0;                  // 0: available_cpus()
  std::function<void(const PostEvalProgress&)> progress;  // after each lap re-solved
};

struct PlanRequest {
  RaceBase race;
  std::vector<int> pit_laps;  // in-laps: a stop at the end of each (in-lap / out-lap maps)
  PostEvalOptions post_evaluation;
  // The heuristic's battery rule; none: the rules' (heuristic_rule_of, api/race_common.hpp).
  std::optional<engine::HeuristicRule> heuristic;
  std::string plot_file;  // Fig. 12 (SVG); empty: none (never from a request body)
};
// "equal-split" or "hold-mid-window" (engine::heuristic_rule_name); InputError naming `field`.
engine::HeuristicRule parse_heuristic_rule(const std::string& text, const std::string& field);
PlanResult compute_plan(const PlanRequest& request);
Report plan_race(const PlanRequest& request);

struct SweepRequest {
  RaceBase race;
  std::vector<int> pit_laps;
  std::optional<double> from_kg;  // default: the least fuel load that finishes (0.1 kg up)
  std::optional<double> to_kg;    // default: the fuel load limit (tank / allowance)
  int points = 21;
  bool refine = true;
  double refine_tolerance_kg = 0.1;
  std::string plot_file;  // Fig. 13
};
inline constexpr int kSweepPointsMax = engine::kSweepPointsMax;
SweepResult compute_sweep(const SweepRequest& request);
Report sweep_fuel(const SweepRequest& request);

struct MpcStepRequest {
  RaceBase race;
  int lap = 1;                // k
  double fuel_used_mj = 0.0;  // E_f,measured: fuel energy used since the start
  double battery_mj = 0.0;    // E_b,measured
  engine::RaceEvents events;  // known so far (energies in J)
};
MpcStepResult compute_mpc_step(const MpcStepRequest& request);
Report mpc_step(const MpcStepRequest& request);

struct SimulateRequest {
  RaceBase race;
  // What the controller is not told in advance; nullopt: the paper's Fig. 14 scenario
  // (default_scenario).
  std::optional<engine::SimulationScenario> scenario;
  PostEvalOptions post_evaluation;
  std::string plot_file;  // Fig. 14
};
SimulateResult compute_simulation(const SimulateRequest& request);
Report simulate_mpc(const SimulateRequest& request);

// The paper's Fig. 14 for the race's N laps (engine::overtake_scenario).
engine::SimulationScenario default_scenario(const ResolvedRace& race);

// Empty when the report's solves succeeded; otherwise what failed.
std::string race_failure(const Report& report);

// ---- JSON (request bodies and the CLI's --events / --scenario files). Energies in MJ.

// {"pit_stops": [{"in_lap": 10}], "safety_cars": [{"first_lap": 20, "last_lap": 22}],
//  "forced": [{"lap": 45, "fuel_mj": 88, "battery_mj": -1}]}; every member optional. `paths`
// (optional) receives the member each engine field was read from (RaceFields::events).
engine::RaceEvents race_events_from_json(const nlohmann::json& doc, const std::string& source,
                                         FieldPaths* paths = nullptr);
// The same with "overrides" instead of "forced" (the driver's, unknown to the controller).
engine::SimulationScenario scenario_from_json(const nlohmann::json& doc, const std::string& source,
                                              FieldPaths* paths = nullptr);

// Request bodies: {"track", "car", "regulations", "grid", "step_m", "laps", "fuel_kg",
// "battery_init_mj", "final_battery_min_mj", "final_fuel_min_kg", "maps": {"normal",
// "in_lap", "out_lap", "safety_car"} (file paths or map ids), ...} plus:
//   plan: "pit_laps": [10, 35], "post_evaluate": false
//   sweep: "pit_laps", "from_kg", "to_kg", "points", "refine", "refine_tolerance_kg"
//   mpc step: "lap", "fuel_used_mj", "battery_mj" (required), "events": {...}
//   simulate: "scenario": {...} (absent: Fig. 14), "post_evaluate"
// Everything but those marked required is optional.
PlanRequest plan_request_from_json(const nlohmann::json& body, const std::string& source);
SweepRequest sweep_request_from_json(const nlohmann::json& body, const std::string& source);
MpcStepRequest mpc_step_request_from_json(const nlohmann::json& body, const std::string& source);
// One lap of an MPC session (the service's POST /v1/mpc/sessions/{id}/laps): the session's race
// definition (a plan request body, already read once) and the lap's measurement {"lap",
// "fuel_mj" (fuel energy used since the start: the step's fuel_used_mj), "battery_mj",
// "events"}. Any other member of the measurement is refused first (it cannot redefine the
// race); the definition's pit_laps are known pit-stop events unless the measurement gives its
// own. Every measurement member is named as the client sent it ("<source>: fuel_mj"), in
// this reader's errors and in the step's.
MpcStepRequest mpc_lap_request_from_json(const nlohmann::json& definition,
                                         const nlohmann::json& measurement,
                                         const std::string& source);
SimulateRequest simulate_request_from_json(const nlohmann::json& body, const std::string& source);

// "10,35" -> {10, 35}; InputError naming `field` for anything but whole numbers.
std::vector<int> parse_lap_list(const std::string& text, const std::string& field);

}  // namespace pitwall::api
