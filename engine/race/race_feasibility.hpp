#pragma once
// Before Ipopt: whether the linear part of Problem 1 — fuel (3)-(6), battery (7)-(11), mass
// (12)-(13) and the map ranges — admits any plan. Each chain is an interval recursion (the
// reachable set of a state after i laps is an interval), so the check is exact: when it passes
// the NLP is feasible (the epigraph rows (63)-(64) can always be met by a large enough T_lap),
// and when it fails it names the constraint that cannot be met and the lap where it bites.
#include <limits>
#include <string>

#include "engine/race/race_problem.hpp"

namespace pitwall::engine {

// The fuel loads m_f with which the fuel and mass chain of Problem 1 admits a plan, all else
// as in the problem (maps, forced allocations, car mass, fuel used before the first lap,
// reserve; problem.fuel_load_kg itself is not used). With R_i = m_f - E_f[i] / H_lhv the fuel
// in the tank at the start of lap i, the chain is R_first = m_f - E_f[first] / H (5), (13),
// R_{i+1} = R_i - ΔE_f[i] / H (3) with ΔE_f[i] in the lap's fuel range (4), m[i] = m_car + R_i
// in the lap's map mass range (12), and R_{N+1} >= reserve (6). The set of R_i from which the
// race can be finished is an interval, computed backwards from [reserve, inf):
//   S_i = [mlo_i - m_car, mhi_i - m_car] ∩ (S_{i+1} + [ΔE_f,lo[i], ΔE_f,hi[i]] / H),
// so the fuel loads that finish are E_f[first] / H + S_first exactly (the battery chain does not
// depend on m_f). The least is not simply the smallest allocations plus the reserve: a map whose
// lowest mass is above the car's dry mass makes the car carry fuel to every lap's start.
struct FuelLoadRange {
  double min_kg = std::numeric_limits<double>::quiet_NaN();  // NaN: no fuel load finishes
  double max_kg = std::numeric_limits<double>::quiet_NaN();  // +inf when no mass range caps it
  // Which constraint sets each end: the race lap number whose map mass range binds (min: the
  // car must still weigh mlo at its start; max: it cannot have burnt down to mhi by then), or 0
  // for the end of the race (min: the smallest allocations and the reserve (6); max: none).
  int min_lap = 0;
  int max_lap = 0;
  int empty_lap = 0;  // when empty: the lap whose mass range cannot be reached
  bool empty() const { return !(min_kg <= max_kg); }
  // Does the fuel load m_f finish (within round-off: 1e-12 relative)?
  bool contains(double fuel_load_kg) const;
};

// `problem` must have laps with models, a positive H_lhv and a finite car mass and fuel used.
FuelLoadRange finishing_fuel_load_range(const RaceProblem& problem);

// Why the least fuel load is what it is, for messages: "the maps' smallest fuel allocations
// over laps 1..57 (88 kg) and the reserve (0 kg)" or "the map's mass range at lap 57 (car at
// least 762 kg at its start) after the smallest fuel allocations before it".
std::string explain_minimum_fuel_load(const RaceProblem& problem, const FuelLoadRange& range);

// ", more than the tank capacity / fuel allowance of 110 kg: ..." when the least fuel load that
// finishes exceeds problem.fuel_load_max_kg, else empty.
std::string above_tank(const RaceProblem& problem, double minimum_fuel_load_kg);

struct RaceFeasibility {
  bool feasible = true;
  std::string constraint;  // e.g. "(6) fuel: E_f[N+1] <= (m_f - reserve) H_lhv"
  int lap = 0;             // race lap number where it bites, 0 for the end of the race
  std::string reason;
  // The least fuel load (kg) with which these maps can finish the race from the given state
  // (finishing_fuel_load_range: exact); NaN when no fuel load does.
  double minimum_fuel_load_kg = std::numeric_limits<double>::quiet_NaN();
  double maximum_fuel_load_kg = std::numeric_limits<double>::quiet_NaN();
};

// `problem` must have passed validate_race_problem.
RaceFeasibility check_race_feasibility(const RaceProblem& problem);

}  // namespace pitwall::engine
