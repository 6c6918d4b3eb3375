#pragma once
// Race plans and solutions as report JSON and tables (api/race_use_cases.hpp lists the
// document shapes). Units in the keys: energies in MJ, masses in kg, times in s.
#include <string>

#include <nlohmann/json.hpp>

#include "api/report.hpp"
#include "engine/race/race_plan.hpp"
#include "engine/race/race_solution.hpp"

namespace pitwall::api {

// One lap: {lap, kind, fuel_mj, battery_mj, battery_start_mj, fuel_used_start_mj, mass_kg,
// fuel_kg, lap_time_s, nominal_s, battery_correction_s, forced, in_range}.
nlohmann::json plan_lap_json(const engine::PlanLap& lap);
// {race_time_s, fuel_mj, fuel_used_end_mj, battery_end_mj, mass_end_kg, fuel_left_kg,
//  warnings, laps [...]}.
nlohmann::json plan_json(const engine::RacePlan& plan);
// plan_json plus {ok, status, reason, binding_constraint, binding_lap, minimum_fuel_load_kg,
// diagnostics {iterations, wall_time_s, ipopt_time_s, variables, constraints, warm_started,
// objective_s, dual_infeasibility, constraint_violation, complementarity, epigraph_gap_s}}.
nlohmann::json solution_json(const engine::RaceSolution& solution);
// Per lap of Δ := y - x: {lap, fuel_diff_mj, battery_diff_mj, battery_start_diff_mj,
// mass_diff_kg, lap_time_diff_s, race_time_diff_s (after the lap, eq. 68)}; total_s.
nlohmann::json comparison_json(const engine::RacePlan& x, const engine::PlanComparison& c);

// "optimal: infeasible: (6) fuel: ..." — empty when ok.
std::string solution_failure(const std::string& what, const engine::RaceSolution& solution);

// A plan as a table: lap, kind, fuel_mj, battery_mj, battery_start_mj, mass_kg, lap_time_s.
Table plan_table(const std::string& title, const engine::RacePlan& plan);

// Missing or non-finite numbers as JSON null.
nlohmann::json finite_or_null(double x);

}  // namespace pitwall::api
