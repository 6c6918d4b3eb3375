#include "engine/track/resample.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/track/raceline.hpp"

namespace pitwall::engine::track {

PeriodicPiecewiseLinear::PeriodicPiecewiseLinear(std::vector<double> knots_m,
                                                 std::vector<double> start, std::vector<double> end,
                                                 double period_m)
    : knots_m_(std::move(knots_m)),
      start_(std::move(start)),
      end_(std::move(end)),
      period_m_(period_m) {
  // Programming errors only: callers validate user input before building a profile.
  if (knots_m_.empty() || knots_m_.size() != start_.size() || knots_m_.size() != end_.size() ||
      knots_m_.front() != 0.0 || !(period_m_ > knots_m_.back())) {
    throw std::invalid_argument("PeriodicPiecewiseLinear: knots must start at 0 and lie in [0, S)");
  }
  cumulative_.resize(knots_m_.size() + 1, 0.0);
  for (std::size_t k = 0; k < knots_m_.size(); ++k) {
    const double next = k + 1 < knots_m_.size() ? knots_m_[k + 1] : period_m_;
    if (!(next > knots_m_[k])) {
      throw std::invalid_argument("PeriodicPiecewiseLinear: knots must increase");
    }
    cumulative_[k + 1] = cumulative_[k] + 0.5 * (start_[k] + end_[k]) * (next - knots_m_[k]);
  }
}

PeriodicPiecewiseLinear PeriodicPiecewiseLinear::through_points(const std::vector<double>& s_m,
                                                                const std::vector<double>& values,
                                                                double period_m) {
  std::vector<double> end(values.size());
  for (std::size_t j = 0; j < values.size(); ++j) end[j] = values[(j + 1) % values.size()];
  return PeriodicPiecewiseLinear(s_m, values, std::move(end), period_m);
}

std::size_t PeriodicPiecewiseLinear::piece_at(double s) const {
  const auto it = std::upper_bound(knots_m_.begin(), knots_m_.end(), s);
  return it == knots_m_.begin() ? 0 : static_cast<std::size_t>(it - knots_m_.begin()) - 1;
}

double PeriodicPiecewiseLinear::value(double s_m) const {
  double r = std::fmod(s_m, period_m_);
  if (r < 0.0) r += period_m_;
  const std::size_t k = piece_at(r);
  const double next = k + 1 < knots_m_.size() ? knots_m_[k + 1] : period_m_;
  const double t = (r - knots_m_[k]) / (next - knots_m_[k]);
  return start_[k] + (end_[k] - start_[k]) * t;
}

double PeriodicPiecewiseLinear::integral(double s_m) const {
  const double turns = std::floor(s_m / period_m_);
  double r = s_m - turns * period_m_;
  if (r >= period_m_) r = 0.0;  // rounding at the period's end
  if (r < 0.0) r = 0.0;
  const std::size_t k = piece_at(r);
  const double next = k + 1 < knots_m_.size() ? knots_m_[k + 1] : period_m_;
  const double len = next - knots_m_[k];
  const double t = r - knots_m_[k];
  return turns * cumulative_.back() + cumulative_[k] + start_[k] * t +
         (end_[k] - start_[k]) * t * t / (2.0 * len);
}

double PeriodicPiecewiseLinear::mean(double from_m, double to_m) const {
  return (integral(to_m) - integral(from_m)) / (to_m - from_m);
}

std::vector<double> PeriodicPiecewiseLinear::cell_means(std::size_t n) const {
  std::vector<double> out(n);
  const double h = period_m_ / static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double centre = static_cast<double>(i) * h;
    out[i] = mean(centre - 0.5 * h, centre + 0.5 * h);
  }
  return out;
}

std::size_t sample_count(double length_m, double step_m) {
  const double n = std::round(length_m / step_m);
  return n < 1.0 ? 1 : static_cast<std::size_t>(n);
}

Polyline resample_closed_polyline(const std::vector<double>& x_m, const std::vector<double>& y_m,
                                  double step_m) {
  const ArcLength arc = closed_arc_length(x_m, y_m);
  const auto fx = PeriodicPiecewiseLinear::through_points(arc.s_m, x_m, arc.length_m);
  const auto fy = PeriodicPiecewiseLinear::through_points(arc.s_m, y_m, arc.length_m);
  const std::size_t n = sample_count(arc.length_m, step_m);
  Polyline out;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = arc.length_m * static_cast<double>(i) / static_cast<double>(n);
    out.x_m.push_back(fx.value(s));
    out.y_m.push_back(fy.value(s));
  }
  return out;
}

}  // namespace pitwall::engine::track
