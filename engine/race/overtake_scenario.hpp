#pragma once
// The MPC case study of the paper's §VI-E (Fig. 14), for an N-lap race (laps scaled from the
// paper's 57): pit stops after laps 10 and 35, announced at their in-laps, and an overtake in laps
// 45-46 that the controller is not told about. On the overtake the driver burns 5 % more fuel than
// the even share and draws 40 % of the battery energy that the plan with the pit stops has at lap
// 45, at most 1 MJ, per lap (so the battery is nearly empty after it); both within the normal
// map's ranges.
#include <vector>

#include "engine/race/race_simulator.hpp"

namespace pitwall::engine {

// Lap `lap_of_57` of the paper's 57-lap race in a race of `laps` laps (at least lap 1).
int scaled_lap(int lap_of_57, int laps);

// The fewest laps the scaled scenario needs (distinct in-laps, the overtake after both stops).
inline constexpr int kOvertakeScenarioMinLaps = 8;

// The two pit stops of Fig. 14, scaled to `laps`.
std::vector<PitStop> overtake_scenario_pit_stops(int laps);

// The whole scenario; solves Problem 1 with the pit stops to find the battery energy at the
// overtake (the full window when that plan fails). setup.maps.normal is required.
SimulationScenario overtake_scenario(const RaceSetup& setup);

}  // namespace pitwall::engine
