#pragma once
// Map builds' nominal lines run along ascending ΔE_f at one ΔE_b and m (api/map_grid.hpp). Once a
// solve fails past the kink of Fig. 8 - the line's last converged point has dT/dΔE_f > 0 - the
// points further up the line are stored as "skipped" instead of solved: they lie further out on
// the rising branch, which converges slowly and at its far end not at all (docs/lap-solver.md,
// Gaps). In a default-grid build without this rule 86 of the 87 points after such a failure
// failed too, each at the cost of two brake phases' full iteration budget (docs/maps.md, "Building
// the data"). With a far-rising cap (the map fit's BranchOptions::far_rising_cap_s), the line also
// stops once a converged point right of the line's fastest so far is more than the cap slower than
// it: the fit does not fit such points, it only holds the map above their line's kink + cap, and
// the points beyond are further up still and the costliest of the line to solve (the regime
// search, docs/lap-solver.md).
// Such a point need not even be solved when the tangent bound of the line's last converged lap
// (engine/lap/rising_tangent.hpp) already lies more than the cap above the fastest: it is stored
// as kFarRisingBoundStatus with the bound as its lap time, which the fit holds the map above
// (MapPoint::lower_bound), and the line stops there. In the paper grid's shards such first far
// points cost a fifth of the solve time (docs/maps.md, "Building the data").
#include <optional>
#include <string>

#include "engine/lap/lap_solution.hpp"

namespace pitwall::api {

// The stored status of a nominal point not solved because its lap time's lower bound lies beyond
// the far-rising cap; its lap_time_s is that bound.
inline constexpr const char* kFarRisingBoundStatus = "far_rising_bound";

class RisingBranchStop {
 public:
  // far_cap_s <= 0: stop after failures only. fuel_power_max_w: P_f,max (27) of the line's car
  // and rules, which caps the tangent's slope; <= 0: no bounds.
  explicit RisingBranchStop(double far_cap_s = 0.0, double fuel_power_max_w = 0.0)
      : far_cap_s_(far_cap_s), fuel_power_max_w_(fuel_power_max_w) {}
  // The outcome of the line's next nominal solve at ΔE_f = fuel_j.
  void observe(double fuel_j, const engine::LapSolution& solution);
  // Before the line's next nominal solve at ΔE_f = fuel_j: the lower bound on its lap time if
  // that lies more than the cap above the line's fastest. Then the point is stored with the
  // bound instead of solved, and the rest of the line is skipped (skip_reason() is set).
  std::optional<double> far_bound_s(double fuel_j);
  // With far_bound_s: why the point was not solved.
  const std::string& bound_reason() const { return bound_reason_; }
  // Non-empty once the rest of the line is to be skipped: the reason to store with each point.
  const std::string& skip_reason() const { return reason_; }

 private:
  double far_cap_s_ = 0.0;
  double fuel_power_max_w_ = 0.0;
  std::optional<double> best_lap_s_;  // the line's fastest converged lap so far, and its ΔE_f
  double best_fuel_j_ = 0.0;
  std::optional<double> last_dt_dfuel_s_per_j_;  // of the last converged point
  double last_fuel_j_ = 0.0;
  double last_objective_s_ = 0.0;
  std::string bound_reason_;
  std::string reason_;
};

}  // namespace pitwall::api
