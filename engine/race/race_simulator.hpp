#pragma once
// A race simulator for the MPC (§VI-E, Fig. 14): lap by lap, the controller gets the measured
// states and the events announced so far, its allocation (or the driver's override) is driven
// by a plant, and the plant's energies become the next measurement. Next to it, the non-causal
// optimum: Problem 1 with every event known in advance, driven by the same plant.
#include <functional>
#include <string>
#include <vector>

#include "engine/race/mpc.hpp"

namespace pitwall::engine {

// What the controller does not know in advance.
struct SimulationScenario {
  std::vector<PitStop> pit_stops;      // announced at the start of their in-lap
  std::vector<SafetyCar> safety_cars;  // announced at the start of their first lap
  // The driver's overrides (e.g. an overtake): applied instead of the MPC's output; the MPC
  // only sees them afterwards, through the measured states.
  std::vector<ForcedAllocation> overrides;
  // Laps with Overtake (2026), announced at the start of their first lap, on the overtake map.
  std::vector<Overtake> overtakes;
};

// The plant: drives one lap with an allocation. The default (map_plant) is the lap's map with
// the energies as allocated; the lap solver can be plugged in here (the lead's post-evaluation).
struct PlantLap {
  int lap = 0;
  LapKind kind = LapKind::kNormal;
  MapInput input;                       // ΔE_f, ΔE_b, m and E_b at the lap's start
  const LapTimeModel* model = nullptr;  // the lap's map
};
struct PlantResult {
  double lap_time_s = 0.0;
  double fuel_j = 0.0;           // fuel energy actually used
  double battery_delta_j = 0.0;  // battery energy actually changed
};
using Plant = std::function<PlantResult(const PlantLap&)>;
PlantResult map_plant(const PlantLap& lap);

struct MpcStep {
  int lap = 0;
  RaceStatus status = RaceStatus::kOptimal;
  Allocation mpc;      // the controller's output for the lap
  Allocation applied;  // what was driven (the override, if any)
  bool overridden = false;
  int iterations = 0;
  double wall_time_s = 0.0;
  double planned_race_time_s = 0.0;  // time already driven + the plan's time for laps k..N
};

struct SimulationResult {
  bool completed = false;
  std::string failure;  // why the simulation stopped early
  RacePlan mpc;         // the laps as driven under the MPC (lap times from the plant)
  RacePlan non_causal;  // Problem 1 with perfect knowledge, driven by the same plant
  RaceSolution non_causal_solution;
  std::vector<MpcStep> steps;
  PlanComparison comparison;  // y = non-causal against x = MPC: Δ := non-causal - MPC (Fig. 14)
  double race_time_difference_s = 0.0;  // T_MPC - T_non-causal (> 0: the MPC is slower)
  double max_update_s = 0.0;
  double mean_update_s = 0.0;
};

// Throws InputError naming "scenario.pit_stops[j].in_lap", ... for bad events, and the setup's
// fields. An MPC update that fails keeps the previous plan's allocation for that lap (noted in
// the plan's warnings); with no previous plan the simulation stops (completed = false), as it
// does when an override would take the battery outside its window.
SimulationResult simulate_race(const RaceSetup& setup, const SimulationScenario& scenario,
                               const Plant& plant = map_plant, const RaceOptions& options = {});

}  // namespace pitwall::engine
