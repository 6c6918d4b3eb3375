#pragma once
// Map builds' nominal lines run along ascending ΔE_f at one ΔE_b and m (api/map_grid.hpp). Up the
// rising branch of Fig. 8 a line stops being solved, for one of two reasons:
// - a solve failed past the kink (the line's last converged point has dT/dΔE_f > 0): the points
//   further up are harder still (docs/lap-solver.md, Gaps) and are stored as "skipped";
// - the line's last converged lap prices fuel above 1 / P_f,max (27), i.e. a joule costs more
//   time than the time at full fuel power it takes. Beyond that the NLP has local minima seconds
//   apart (docs/lap-solver.md, "Rising branch"), so a solve there is no data point, and no race
//   plan comes near it (docs/lap-solver.md, "Which laps races use"). The next point is stored
//   as kFarRisingBoundStatus with the tangent bound of that lap (engine/lap/rising_tangent.hpp)
//   as its lap time, which the fit holds the map above (MapPoint::lower_bound); the rest of the
//   line is skipped.
#include <optional>
#include <string>

#include "engine/lap/lap_solution.hpp"

namespace pitwall::api {

// The stored status of a nominal point not solved because it lies beyond the price of full-power
// time; its lap_time_s is the tangent bound of the line's last converged lap.
inline constexpr const char* kFarRisingBoundStatus = "far_rising_bound";

class RisingBranchStop {
 public:
  // fuel_power_max_w: P_f,max (27) of the line's car and rules; <= 0: no bounds, failures only.
  explicit RisingBranchStop(double fuel_power_max_w = 0.0) : fuel_power_max_w_(fuel_power_max_w) {}
  // The outcome of the line's next nominal solve at ΔE_f = fuel_j.
  void observe(double fuel_j, const engine::LapSolution& solution);
  // Before the line's next nominal solve at ΔE_f = fuel_j: the lower bound on its lap time when
  // the last converged lap priced fuel above 1 / P_f,max. Then the point is stored with the bound
  // instead of solved, and the rest of the line is skipped (skip_reason() is set).
  std::optional<double> far_bound_s(double fuel_j);
  // With far_bound_s: why the point was not solved.
  const std::string& bound_reason() const { return bound_reason_; }
  // Non-empty once the rest of the line is to be skipped: the reason to store with each point.
  const std::string& skip_reason() const { return reason_; }

 private:
  double fuel_power_max_w_ = 0.0;
  std::optional<double> last_dt_dfuel_s_per_j_;  // of the last converged point
  double last_fuel_j_ = 0.0;
  double last_objective_s_ = 0.0;
  std::string bound_reason_;
  std::string reason_;
};

}  // namespace pitwall::api
