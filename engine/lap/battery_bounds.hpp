#pragma once
// When the battery path bounds (40)-(41) cannot change a lap.
//
// The nominal lap (no path bounds, §V) and the lap with bounds differ only by the rows
// 0 <= E_b,i <= window on the node states. If the nominal solution's E_b stays inside the window,
// it satisfies those rows, and with zero multipliers for them its KKT conditions are those of the
// bounded problem: it is the bounded lap's solution too, with the same lap time. A nominal
// solution's states are E_b,i = E_b,init + c_i, with c_i the energy drawn up to node i, which
// does not depend on E_b,init (nothing in the nominal problem does); so one nominal solve answers
// every E_b,init of a battery-limit line in the range below, where Delta T_b (59)-(62) is 0 by
// construction, and the solver is only needed where a bound is active.
#include "engine/lap/lap_solution.hpp"

namespace pitwall::engine {

struct BatteryInitRange {
  double lo_j = 0.0, hi_j = -1.0;  // empty when lo_j > hi_j
  bool contains(double battery_init_j, double tolerance_j = 1.0) const {
    return battery_init_j >= lo_j - tolerance_j && battery_init_j <= hi_j + tolerance_j;
  }
};

// The E_b,init for which a nominal lap (its e_b_j at every node, from any E_b,init, and its end
// E_b,init + battery_delta_j at s = S) keeps 0 <= E_b <= window_j everywhere; empty if none does
// or the solution has no trajectory.
BatteryInitRange inactive_battery_bounds_range(const LapSolution& nominal, double window_j);

}  // namespace pitwall::engine
