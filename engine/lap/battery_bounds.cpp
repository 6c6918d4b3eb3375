#include "engine/lap/battery_bounds.hpp"

#include <algorithm>

namespace pitwall::engine {

BatteryInitRange inactive_battery_bounds_range(const LapSolution& nominal, double window_j) {
  BatteryInitRange r;
  const auto& e = nominal.trajectory.e_b_j;
  if (e.empty()) return r;
  const auto [lo_it, hi_it] = std::minmax_element(e.begin(), e.end());
  // E_b,i = E_b,init + (e_i - e_0), and E_b(S) = E_b,init + Delta E_b: the lowest of them stays
  // >= 0, the highest <= window.
  const double end = nominal.energy.battery_delta_j;
  const double lowest = std::min(*lo_it - e.front(), end);
  const double highest = std::max(*hi_it - e.front(), end);
  r.lo_j = -lowest;
  r.hi_j = window_j - highest;
  return r;
}

}  // namespace pitwall::engine
