#include "api/rising_branch_stop.hpp"

#include <cstdio>

#include "engine/lap/rising_tangent.hpp"

namespace pitwall::api {

void RisingBranchStop::observe(double fuel_j, const engine::LapSolution& solution) {
  if (!reason_.empty()) return;
  if (solution.converged()) {
    last_dt_dfuel_s_per_j_ = solution.sensitivities.dt_dfuel_s_per_j;
    last_fuel_j_ = fuel_j;
    last_objective_s_ = solution.warm_start.origin.valid ? solution.warm_start.origin.objective_s
                                                         : solution.lap_time_s;
    return;
  }
  // Only the solver's own giving up counts: an infeasible allocation says nothing about the
  // points beyond it, and a time limit depends on how busy the machine is (map builds let the
  // iteration budget bind so that which points converge does not). A failure before the kink
  // (or with nothing converged yet) may be a bad warm start, not the rising branch.
  const bool gave_up = solution.status == engine::LapStatus::kIterationLimit ||
                       solution.status == engine::LapStatus::kNumericalFailure;
  if (!gave_up || !last_dt_dfuel_s_per_j_ || *last_dt_dfuel_s_per_j_ <= 0.0) return;
  char text[320];
  std::snprintf(text, sizeof text,
                "skipped: the solve at %.3f MJ on this line failed on the rising branch of "
                "Fig. 8 (%s; dT/dΔE_f = %+.3f s/MJ at %.3f MJ), and points with more fuel are "
                "harder still (docs/maps.md)",
                fuel_j / 1e6, engine::to_string(solution.status), *last_dt_dfuel_s_per_j_ * 1e6,
                last_fuel_j_ / 1e6);
  reason_ = text;
}

std::optional<double> RisingBranchStop::far_bound_s(double fuel_j) {
  if (!reason_.empty() || !(fuel_power_max_w_ > 0.0) || !last_dt_dfuel_s_per_j_)
    return std::nullopt;
  const double full_power_price = 1.0 / fuel_power_max_w_;  // s/J
  if (!(*last_dt_dfuel_s_per_j_ > full_power_price)) return std::nullopt;
  const auto bound = engine::rising_tangent_s(last_objective_s_, *last_dt_dfuel_s_per_j_,
                                              last_fuel_j_, fuel_j, fuel_power_max_w_);
  if (!bound) return std::nullopt;
  char text[420];
  std::snprintf(text, sizeof text,
                "not solved: its lap time is at least %.3f s, the tangent of the lap at %.3f MJ "
                "(%.3f s, dT/dΔE_f = %+.3f s/MJ, engine/lap/rising_tangent.hpp), which prices "
                "fuel above 1 / P_f,max = %.3f s/MJ, where the lap NLP's local minima lie "
                "seconds apart; the fit holds the map above it (docs/maps.md)",
                *bound, last_fuel_j_ / 1e6, last_objective_s_, *last_dt_dfuel_s_per_j_ * 1e6,
                full_power_price * 1e6);
  bound_reason_ = text;
  std::snprintf(text, sizeof text,
                "skipped: the lap at %.3f MJ on this line prices fuel above 1 / P_f,max "
                "(dT/dΔE_f = %+.3f s/MJ); points with more fuel lie further up the rising branch "
                "of Fig. 8, where the fit only holds the map above its bounds (docs/maps.md)",
                last_fuel_j_ / 1e6, *last_dt_dfuel_s_per_j_ * 1e6);
  reason_ = text;
  return bound;
}

}  // namespace pitwall::api
