#include "api/rising_branch_stop.hpp"

#include <cstdio>

namespace pitwall::api {

void RisingBranchStop::observe(double fuel_j, const engine::LapSolution& solution) {
  if (!reason_.empty()) return;
  if (solution.converged()) {
    last_dt_dfuel_s_per_j_ = solution.sensitivities.dt_dfuel_s_per_j;
    last_fuel_j_ = fuel_j;
    return;
  }
  // An infeasible allocation says nothing about the points beyond it; a failure before the
  // kink (or with nothing converged yet) may be a bad warm start, not the rising branch.
  if (solution.status == engine::LapStatus::kInfeasible ||
      solution.status == engine::LapStatus::kInvalidInput ||
      solution.status == engine::LapStatus::kBusy || !last_dt_dfuel_s_per_j_ ||
      *last_dt_dfuel_s_per_j_ <= 0.0)
    return;
  char text[320];
  std::snprintf(text, sizeof text,
                "skipped: the solve at %.3f MJ on this line failed on the rising branch of "
                "Fig. 8 (%s; dT/dΔE_f = %+.3f s/MJ at %.3f MJ), and points with more fuel are "
                "harder still (docs/maps.md)",
                fuel_j / 1e6, engine::to_string(solution.status), *last_dt_dfuel_s_per_j_ * 1e6,
                last_fuel_j_ / 1e6);
  reason_ = text;
}

}  // namespace pitwall::api
