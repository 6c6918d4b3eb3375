#pragma once
// The pieces the race presenters (api/race_*_presenter.cpp) build their documents and tables
// from (api/race_use_cases.hpp lists the document shapes). Units in the keys: energies in MJ,
// masses in kg, times in s.
#include <string>

#include <nlohmann/json.hpp>

#include "api/race_setup.hpp"
#include "api/report.hpp"
#include "api/svg_plot.hpp"
#include "engine/race/race_events.hpp"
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
// objective_s, dual_infeasibility, constraint_violation, complementarity, epigraph_gap_s,
// summary ("optimal, 19 iterations, 177.5 ms")}}.
nlohmann::json solution_json(const engine::RaceSolution& solution);
// Per lap of Δ := y - x: {lap, fuel_diff_mj, battery_diff_mj, battery_start_diff_mj,
// mass_diff_kg, lap_time_diff_s, race_time_diff_s (after the lap, eq. 68)}; total_s.
nlohmann::json comparison_json(const engine::RacePlan& x, const engine::PlanComparison& c);
// {pit_stops [{in_lap}], safety_cars [{first_lap, last_lap}], <forced_key> [{lap, fuel_mj,
// battery_mj}]} (a forced allocation's missing part is null).
nlohmann::json events_json(const engine::RaceEvents& events, const char* forced_key = "forced");

// "optimal: infeasible: (6) fuel: ..." — empty when ok.
std::string solution_failure(const std::string& what, const engine::RaceSolution& solution);

// The plan at `plan_pointer` of the document ("/heuristic", "/plan") as a table, one row per
// lap: lap, kind, fuel_mj, battery_mj, battery_start_mj, mass_kg, lap_time_s.
Table plan_table(const std::string& title, const nlohmann::json& document,
                 const std::string& plan_pointer);

// The notes every race report starts with: the maps used, the race's own notes, the fuel load
// and where it came from (the last note).
void add_race_notes(const ResolvedRace& race, Report& report);

// Writes `chart` to `file` (nothing when empty): "plot_file" in the document and a note.
void write_plot(const svg::Chart& chart, const std::string& file, const std::string& field,
                Report& report);

// Missing or non-finite numbers as JSON null.
nlohmann::json finite_or_null(double x);

}  // namespace pitwall::api
