#pragma once
// A lower bound on the lap time further up the rising branch of Fig. 8, from a lap solved lower
// down the same line of constant (ΔE_b, m, E_b,init).
//
// Right of the kink the lap time T(ΔE_f) is convex in the fuel allocation: each further MJ has
// to be burned by costlier means (more time at full power, then fuel against the brakes), and
// the fuel price dT/dΔE_f - the multiplier of (36) - grows along every line the map grids solve
// (default car: 0.59, 0.94, 4.04 s/MJ at 94, 96, 98 MJ). A convex function lies above its
// tangent, so T(ΔE_f) >= T_0 + dT/dΔE_f|_0 (ΔE_f - ΔE_f,0) for ΔE_f > ΔE_f,0.
// The NLP is not convex, so this is a measured property, not a theorem: along 30 map lines every
// converged lap lay above the tangent of the lap below it (docs/lap-solver.md, "Far up the rising
// branch"). The slope is capped at 1 / P_f,max: a price above that (more time at full power would
// be cheaper) can be a slow family's of local minima, whose tangent need not bound the faster
// family, so the bound stays lower where the price is suspect.
// User: map builds, which store the point after a line's first lap priced above 1 / P_f,max as
// this bound instead of solving it (api/rising_branch_stop.hpp).
#include <algorithm>
#include <optional>

#include "engine/lap/lap_problem.hpp"
#include "engine/lap/lap_solution.hpp"

namespace pitwall::engine {

// The tangent bound at fuel_j from a lap of lap_s at from_fuel_j with fuel price
// dt_dfuel_s_per_j; only up the line (fuel_j > from_fuel_j), else nullopt.
inline std::optional<double> rising_tangent_s(double lap_s, double dt_dfuel_s_per_j,
                                              double from_fuel_j, double fuel_j,
                                              double fuel_power_max_w) {
  if (!(fuel_j > from_fuel_j) || !(fuel_power_max_w > 0.0)) return std::nullopt;
  const double slope = std::min(dt_dfuel_s_per_j, 1.0 / fuel_power_max_w);
  return lap_s + slope * (fuel_j - from_fuel_j);
}

// The bound at `problem` from the lap a warm start came from, when that lap lies lower down the
// problem's line (same ΔE_b, m and variant; same E_b,init when the battery path bounds are on).
inline std::optional<double> rising_tangent_s(const WarmStart& warm, const LapProblem& problem,
                                              double fuel_power_max_w) {
  const WarmStart::Origin& o = warm.origin;
  // Without (36) there is no line in the fuel allocation to bound along.
  if (!problem.model.fuel_energy || !o.valid || o.battery_delta_j != problem.battery_delta_j ||
      o.mass_kg != problem.mass_kg ||
      o.battery_path_bounds != problem.variant.battery_path_bounds ||
      (problem.variant.battery_path_bounds && o.battery_init_j != problem.battery_init_j))
    return std::nullopt;
  return rising_tangent_s(o.objective_s, o.dt_dfuel_s_per_j, o.fuel_j, problem.fuel_j,
                          fuel_power_max_w);
}

}  // namespace pitwall::engine
