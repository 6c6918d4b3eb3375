#pragma once
// A race as strategists describe it: N laps, the maps by lap kind, the fuel load and the car,
// and the events that change which map a lap uses or fix its allocation (§VI-E, Appendix A).
// From these, Problem 1 over the whole race (the non-causal plan) and Problem 3 from lap k.
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "engine/model/limits.hpp"
#include "engine/race/race_problem.hpp"

namespace pitwall::engine {

struct RaceMaps {
  LapTimeModelPtr normal;      // M
  LapTimeModelPtr in_lap;      // M_in-lap (70): needed only with pit stops
  LapTimeModelPtr out_lap;     // M_out-lap (71): needed only with pit stops
  LapTimeModelPtr safety_car;  // needed only with safety-car laps
  LapTimeModelPtr overtake;    // needed only with Overtake laps

  const LapTimeModelPtr& for_kind(LapKind kind) const;
};

// A pit stop: lap in_lap uses the in-lap map, lap in_lap + 1 the out-lap map.
struct PitStop {
  int in_lap = 0;
};

// Laps first_lap..last_lap of one event, each on the event's map.
struct LapPeriod {
  int first_lap = 0;
  int last_lap = 0;
};
// Laps behind the safety car: the safety-car map.
using SafetyCar = LapPeriod;
// Laps with Overtake (2026): the overtake map. Under the 2026 rules a driver within a second of
// the car ahead gets it at the detection point, so a strategist learns of it lap by lap.
using Overtake = LapPeriod;

// A forced allocation (e.g. an overtake: more fuel, heavy battery use): the given energies of
// that lap are fixed. At least one of them is set.
struct ForcedAllocation {
  int lap = 0;
  std::optional<double> fuel_j;
  std::optional<double> battery_delta_j;
};

struct RaceEvents {
  std::vector<PitStop> pit_stops;
  std::vector<SafetyCar> safety_cars;
  std::vector<ForcedAllocation> forced;
  std::vector<Overtake> overtakes;

  // Each event against its table (engine/race/race_limits.hpp), named "pit_stops[j].in_lap",
  // "forced[j].fuel_j", ... (event_field); the race's own laps are validate_events' check.
  std::vector<FieldProblem> problems(const FieldNamer& namer = {}) const;
};

// Everything about the race that is fixed before the start.
struct RaceSetup {
  int laps = 0;  // N
  RaceMaps maps;
  double fuel_load_kg = 0.0;
  double car_mass_kg = 0.0;
  double h_lhv_j_per_kg = 0.0;
  double battery_window_j = 4e6;
  std::optional<double> initial_battery_j;  // default: full window (8)
  double final_battery_min_j = 0.0;
  double final_fuel_min_kg = 0.0;
  double fuel_load_max_kg = std::numeric_limits<double>::infinity();

  // Every value outside race_setup_limit_table() (engine/race/race_limits.hpp).
  std::vector<FieldProblem> problems(const FieldNamer& namer = {}) const;
};

// Throws InputError naming the field (prefix + "pit_stops[j].in_lap", ...): events on laps that
// do not exist, pit stops, safety-car periods or forced allocations that overlap, a forced
// allocation with no energy or one outside its lap's map range, a map missing for a lap kind
// that the events need, N < 1.
void validate_events(const RaceSetup& setup, const RaceEvents& events,
                     const std::string& prefix = "events.");

// The kind of every lap 1..N (index 0 = lap 1). Events must be valid.
std::vector<LapKind> lap_kinds(const RaceSetup& setup, const RaceEvents& events);

// Problem 1 over laps 1..N with every event known (the non-causal plan). Validates.
RaceProblem race_problem(const RaceSetup& setup, const RaceEvents& events);

// Problem 3 at the start of lap k: laps k..N from the measured consumed fuel energy and
// battery energy; forced allocations before lap k are history and ignored.
struct MpcMeasurement {
  int lap = 1;               // k
  double fuel_used_j = 0.0;  // E_f,measured: fuel energy consumed since the start
  double battery_j = 0.0;    // E_b,measured

  // Every value outside mpc_measurement_limit_table() (engine/race/race_limits.hpp).
  std::vector<FieldProblem> problems(const FieldNamer& namer = {}) const;
};
// Throws InputError naming "measured.lap", "measured.fuel_used_j", "measured.battery_j" (outside
// the battery window or lap k's map range) and the events' fields.
RaceProblem mpc_problem(const RaceSetup& setup, const RaceEvents& known,
                        const MpcMeasurement& measured);

}  // namespace pitwall::engine
