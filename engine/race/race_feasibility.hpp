#pragma once
// Before Ipopt: whether the linear part of Problem 1 — fuel (3)-(6), battery (7)-(11), mass
// (12)-(13) and the map ranges — admits any plan. Each chain is an interval recursion (the
// reachable E_f or E_b after i laps is an interval), so the check is exact: when it passes the
// NLP is feasible (the epigraph rows (63)-(64) can always be met by a large enough T_lap), and
// when it fails it names the constraint that cannot be met and the lap where it bites.
#include <limits>
#include <string>

#include "engine/race/race_problem.hpp"

namespace pitwall::engine {

struct RaceFeasibility {
  bool feasible = true;
  std::string constraint;  // e.g. "(6) fuel: E_f[N+1] <= (m_f - reserve) H_lhv"
  int lap = 0;             // race lap number where it bites, 0 for the end of the race
  std::string reason;
  // The least fuel load (kg) with which these maps can finish the race from the given state:
  // the maps' smallest fuel allocations (and forced ones) plus fuel already used and the reserve.
  double minimum_fuel_load_kg = std::numeric_limits<double>::quiet_NaN();
};

// `problem` must have passed validate_race_problem.
RaceFeasibility check_race_feasibility(const RaceProblem& problem);

}  // namespace pitwall::engine
