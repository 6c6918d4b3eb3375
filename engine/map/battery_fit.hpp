#pragma once
// The battery-limit correction ΔT_b = max{0, ΔT_lower, ΔT_upper} of eqs. (59)-(62), fitted to
// the residuals r = T - T_nom(ΔE_f, ΔE_b, m) of the points solved with battery path bounds.
//
// The paper separates affected from unaffected points by a weighted linear SVM with hinge loss
// in the (E_b,init, ΔT) plane, weighting affected points more so that the correction is
// conservative. This is a documented variant of that (docs/maps.md):
//  1. Slices: points are grouped by ΔE_b (exact grid values, or equal-count bins when there are
//     more than max_slices values). A point is affected when r > threshold. In each slice the
//     lower-bound region E_b,init <= E_l and the upper-bound region E_b,init >= E_u are decision
//     stumps, each maximising (affected - unaffected) points inside it; affected points outside
//     both are noise and ignored (a lap-time penalty from a bound grows monotonically towards
//     that bound, an isolated large residual in the middle does not come from one).
//  2. For each bound x, with one slope κ_x shared by all slices and one offset c_j per slice that
//     has affected points, minimise the convex piecewise-quadratic (squared-hinge) loss
//       sum_affected  w_a [under ? f_u : 1] (κ E + c_j - r)^2  +  sum_unaffected w_u max(0, κ E +
//       c_j)^2
//     exactly, by a damped active-set Newton iteration. Underestimating an affected point costs
//     f_u times more than overestimating it: the correction errs on the conservative side. The
//     unaffected term is the SVM's margin side: the correction must be inactive (<= 0) there.
//  3. A slice without affected points only bounds its offset: c_j <= -max(κ E) over its points
//     (the correction must stay inactive on all of them).
//  4. ζ_x(ΔE_b) is a small tanh network through the offsets (least squares with the same
//     under-prediction penalty) and below the bounds of step 3, trained by LM.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/map/lap_time_map.hpp"
#include "engine/map/lm_trainer.hpp"
#include "engine/map/map_fit_options.hpp"
#include "engine/map/map_point.hpp"

namespace pitwall::engine {

struct BatterySlice {
  double battery_delta_j = 0.0;  // mean ΔE_b of the slice's points
  double offset_s = 0.0;         // c_j from step 2, or the bound of step 3
  std::size_t affected = 0;      // points affected by this bound in the slice
  bool bound_only = false;       // true: no affected points, offset is an upper bound
};

struct BatterySideReport {
  std::size_t affected = 0;
  int newton_iterations = 0;
  std::vector<BatterySlice> slices;
  LmReport zeta;
};

struct BatteryFitReport {
  BatteryZetaForm zeta_form = BatteryZetaForm::kPaper;  // the form fitted (kept, under auto)
  // Under auto (map_fit.cpp): each form's RMSE on the battery-limit validation points; NaN
  // when the form was not fitted.
  double paper_validation_rmse_s = NAN;
  double network_validation_rmse_s = NAN;
  double threshold_s = 0.0;
  std::size_t slices = 0;
  std::size_t ignored = 0;  // residual above the threshold but outside both bound regions
  BatterySideReport lower;
  BatterySideReport upper;
  std::vector<std::string> warnings;
};

struct BatteryFit {
  BatteryCorrection lower;
  BatteryCorrection upper;
  BatteryFitReport report;
};

// `points`: the battery-limit training points; `residual_s[i]`: the bounds' effect at point i
// (T_i - T_nom, or T_i minus its line's plateau: map_fit.cpp); point i is affected when it
// exceeds `thresholds_s[i]` (report.threshold_s is the largest).
BatteryFit fit_battery_correction(const std::vector<MapPoint>& points,
                                  const std::vector<double>& residual_s,
                                  const std::vector<double>& thresholds_s,
                                  const BatteryFitOptions& options, std::uint64_t seed);
// The same threshold for every point.
BatteryFit fit_battery_correction(const std::vector<MapPoint>& points,
                                  const std::vector<double>& residual_s, double threshold_s,
                                  const BatteryFitOptions& options, std::uint64_t seed);

}  // namespace pitwall::engine
