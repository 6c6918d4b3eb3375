#pragma once
// Resampling a closed loop to a constant step along the path.
//
// The loop length S is fixed by the input (the polyline's length, or the sum of the segment
// lengths); the step actually used is S / n with n = round(S / requested step), so that the
// samples s_i = i * S / n tile the loop exactly and no sample is left over at the finish line.
// A sampled quantity (curvature, slope) is the mean of the underlying piecewise-linear profile
// over the sample's cell [s_i - h/2, s_i + h/2): this keeps the integral of the curvature (the
// heading change) exact at every step, and an arc shorter than the step still turns the car.
#include <cstddef>
#include <vector>

namespace pitwall::engine::track {

// A periodic profile on [0, S): piece k runs from knots_m[k] to knots_m[k+1] (the last one to
// S) and goes linearly from start[k] to end[k]. Jumps between pieces are allowed (a segment
// description's curvature jumps where a straight meets an arc).
class PeriodicPiecewiseLinear {
 public:
  PeriodicPiecewiseLinear(std::vector<double> knots_m, std::vector<double> start,
                          std::vector<double> end, double period_m);
  // The continuous profile through (s_m[j], values[j]), closing back to values[0] at S.
  static PeriodicPiecewiseLinear through_points(const std::vector<double>& s_m,
                                                const std::vector<double>& values, double period_m);

  double period_m() const { return period_m_; }
  double value(double s_m) const;     // right-continuous at the knots
  double integral(double s_m) const;  // from 0 to s (any real s: periodic extension)
  double mean(double from_m, double to_m) const;
  // Means over the n cells of width S/n centred at s_i = i * S / n (cell 0 straddles s = 0).
  std::vector<double> cell_means(std::size_t n) const;

 private:
  std::size_t piece_at(double s_in_period) const;
  std::vector<double> knots_m_, start_, end_, cumulative_;
  double period_m_ = 0.0;
};

// n = round(length / step), at least 1.
std::size_t sample_count(double length_m, double step_m);

// Points at s_i = i * S / n on the closed polyline (linear interpolation between the input
// points), for plots and for checking that resampling keeps the loop length.
struct Polyline {
  std::vector<double> x_m;
  std::vector<double> y_m;
};
Polyline resample_closed_polyline(const std::vector<double>& x_m, const std::vector<double>& y_m,
                                  double step_m);

}  // namespace pitwall::engine::track
