#pragma once
// The valid ranges of a race's inputs (engine/model/limits.hpp), one table per struct: the
// setup (RaceSetup), its events (PitStop, SafetyCar, ForcedAllocation), an MPC measurement and
// a fuel-load sweep. Within these, the race bounds them further (events on the race's laps, a
// fuel load within the tank and the allowance, energies within the battery window): those
// relations are validate_events', race_problem's and sweep_fuel_load's checks.
#include <cstddef>
#include <string>
#include <vector>

#include "engine/model/limits.hpp"
#include "engine/race/fuel_sweep.hpp"
#include "engine/race/race_events.hpp"

namespace pitwall::engine {

inline constexpr int kRaceLapsMax = 200;
inline constexpr int kSweepPointsMax = 201;

const std::vector<LimitRow<RaceSetup>>& race_setup_limit_table();
const std::vector<LimitRow<PitStop>>& pit_stop_limit_table();
// A period of laps: safety cars and Overtake periods alike (LapPeriod).
const std::vector<LimitRow<SafetyCar>>& safety_car_limit_table();
const std::vector<LimitRow<ForcedAllocation>>& forced_allocation_limit_table();
const std::vector<LimitRow<MpcMeasurement>>& mpc_measurement_limit_table();
const std::vector<LimitRow<FuelSweepOptions>>& fuel_sweep_limit_table();

// The engine's name of a member of event j of a list: "pit_stops[0].in_lap", "forced[2].fuel_j"
// (`member` empty: "safety_cars[1]"). Readers bind these names to the members they read.
std::string event_field(const char* list, std::size_t j, const char* member = "");

}  // namespace pitwall::engine
