#pragma once
// The paper's race figures as SVG charts (api/svg_plot.hpp), lap number on the x axis:
//   Fig. 12 plan_chart: optimal vs heuristic ΔE_f, ΔE_b, E_b, and Δm, ΔT_lap, ΔT_race with
//           Δ := heuristic - optimal;
//   Fig. 13 sweep_chart: race time against the fuel load, and its increase over the optimum;
//   Fig. 14 simulation_chart: MPC vs non-causal ΔE_f, ΔE_b, E_b, and ΔT_lap, ΔT_race with
//           Δ := non-causal - MPC; pit stops and the driver's overrides shaded.
#include <string>
#include <vector>

#include "api/svg_plot.hpp"
#include "engine/race/fuel_sweep.hpp"
#include "engine/race/race_plan.hpp"
#include "engine/race/race_simulator.hpp"

namespace pitwall::api {

svg::Chart plan_chart(const std::string& title, const engine::RacePlan& optimal,
                      const engine::RacePlan& heuristic, const engine::PlanComparison& diff,
                      const std::vector<int>& pit_laps);

svg::Chart sweep_chart(const std::string& title, const engine::FuelSweepResult& sweep);

svg::Chart simulation_chart(const std::string& title, const engine::SimulationResult& result,
                            const engine::SimulationScenario& scenario);

}  // namespace pitwall::api
