#include "engine/race/overtake_scenario.hpp"

#include <algorithm>
#include <cmath>

#include "engine/race/race_solver.hpp"

namespace pitwall::engine {

int scaled_lap(int lap_of_57, int laps) {
  return std::max(1, static_cast<int>(std::lround(lap_of_57 * static_cast<double>(laps) / 57.0)));
}

std::vector<PitStop> overtake_scenario_pit_stops(int laps) {
  return {{scaled_lap(10, laps)}, {scaled_lap(35, laps)}};
}

SimulationScenario overtake_scenario(const RaceSetup& setup) {
  const int n = setup.laps;
  SimulationScenario s;
  s.pit_stops = overtake_scenario_pit_stops(n);
  const auto& r = setup.maps.normal->ranges();
  // The battle for position: more fuel than the even share, and the battery drawn almost empty
  // over the two laps: 40 % of what the plan with the pit stops (and without the battle) has at
  // its start, per lap, at most 1 MJ per lap.
  const int overtake = scaled_lap(45, n);
  double battery_start_j = setup.battery_window_j;
  const RaceSolution plan = solve_race(race_problem(setup, {s.pit_stops, {}, {}, {}}));
  if (plan.ok() && overtake <= static_cast<int>(plan.plan.laps.size()))
    battery_start_j = plan.plan.laps[overtake - 1].battery_j;
  const double even_j = setup.fuel_load_kg * setup.h_lhv_j_per_kg / n;
  const double fuel_j = std::clamp(1.05 * even_j, r.fuel_j.min, r.fuel_j.max);
  const double battery_j = std::clamp(-std::min(1.0e6, 0.4 * battery_start_j),
                                      r.battery_delta_j.min, std::min(0.0, r.battery_delta_j.max));
  s.overrides = {{overtake, fuel_j, battery_j}, {overtake + 1, fuel_j, battery_j}};
  return s;
}

}  // namespace pitwall::engine
