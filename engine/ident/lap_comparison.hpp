#pragma once
// A model lap against a measured lap: the model's speed at the measured samples' places on the
// line, corner minima and top speed (the figures of `car fit`'s report), and the weighted
// residuals the refinement minimises.
#include <vector>

#include "engine/ident/car_fit.hpp"

namespace pitwall::engine::ident {

// A model lap's speed along the line: samples at s_m (ascending, in [0, length_m)), periodic.
struct ModelTrace {
  double length_m = 0.0;
  std::vector<double> s_m;
  std::vector<double> v_mps;
  double lap_time_s = 0.0;
};

// Corner minima of the measured lap: local minima of its speed that rise by `prominence_mps` on
// both sides (the apex finder of the QSS lap, engine/qss/apexes.hpp), at their places on the line.
std::vector<std::size_t> measured_corners(const MeasuredLap& lap, double prominence_mps);

// The model's local speed minimum nearest to a measured corner minimum, within this distance, is
// its corner speed: the two apexes need not sit at the same sample.
inline constexpr double kCornerSearchM = 60.0;

// `s_on_line`: the measured samples' places (positions_on_line); `corners`: indices of the
// measured corner minima.
LapComparison compare_lap(const MeasuredLap& lap, const std::vector<double>& s_on_line,
                          const std::vector<std::size_t>& corners, const ModelTrace& model);

struct ResidualWeights {
  double corner = 3.0;
  double top_speed = 3.0;
};
// Speed differences at every measured sample (m/s), then each corner minimum and the top speed
// times their weights: what the refinement's least squares sums.
std::vector<double> weighted_residuals(const LapComparison& comparison,
                                       const ResidualWeights& weights);
std::size_t residual_count(std::size_t samples, std::size_t corners);

// The change of a lap's shift along the line, within +-max_change_m, that minimises the sum of
// squared weighted residuals against a model lap (a 0.5 m grid, then a golden-section search in
// the best cell): how a lap is aligned to a car's own lap when the car is not being fitted.
double best_shift_change(const MeasuredLap& lap, const std::vector<double>& s_on_line,
                         const std::vector<std::size_t>& corners, const ModelTrace& model,
                         const ResidualWeights& weights, double max_change_m);

}  // namespace pitwall::engine::ident
