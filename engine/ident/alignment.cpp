#include "engine/ident/alignment.hpp"

#include <algorithm>
#include <cmath>

namespace pitwall::engine::ident {
namespace {

double correlation_at(const MeasuredLap& lap, double scale, double shift, double length_m,
                      const std::vector<double>& ref_s, const std::vector<double>& ref_v) {
  const std::size_t n = lap.speed_mps.size();
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const double x = lap.speed_mps[j];
    const double y = periodic_interpolate(
        ref_s, ref_v, length_m, wrap_on_line(scale * lap.distance_m[j] + shift, length_m));
    sx += x;
    sy += y;
    sxx += x * x;
    syy += y * y;
    sxy += x * y;
  }
  const double nn = static_cast<double>(n);
  const double cov = sxy - sx * sy / nn;
  const double vx = sxx - sx * sx / nn, vy = syy - sy * sy / nn;
  return vx > 0.0 && vy > 0.0 ? cov / std::sqrt(vx * vy) : 0.0;
}

}  // namespace

double wrap_on_line(double s_m, double length_m) {
  double r = std::fmod(s_m, length_m);
  if (r < 0.0) r += length_m;
  return r >= length_m ? 0.0 : r;
}

double periodic_interpolate(const std::vector<double>& s_m, const std::vector<double>& y,
                            double length_m, double at_m) {
  const double s = wrap_on_line(at_m, length_m);
  const auto it = std::upper_bound(s_m.begin(), s_m.end(), s);
  const std::size_t hi = static_cast<std::size_t>(it - s_m.begin());
  const std::size_t i0 = hi == 0 ? s_m.size() - 1 : hi - 1;
  const std::size_t i1 = hi == s_m.size() ? 0 : hi;
  double s0 = s_m[i0], s1 = s_m[i1];
  if (hi == 0) s0 -= length_m;
  if (hi == s_m.size()) s1 += length_m;
  if (s1 - s0 <= 0.0) return y[i0];
  const double w = (s - s0) / (s1 - s0);
  return y[i0] + w * (y[i1] - y[i0]);
}

std::vector<double> positions_on_line(const MeasuredLap& lap, const AlignmentResult& alignment,
                                      double length_m) {
  std::vector<double> s(lap.distance_m.size());
  for (std::size_t j = 0; j < s.size(); ++j)
    s[j] = wrap_on_line(alignment.distance_scale * lap.distance_m[j] + alignment.shift_m, length_m);
  return s;
}

AlignmentResult align_to_reference(const MeasuredLap& lap, double length_m,
                                   const std::vector<double>& reference_s_m,
                                   const std::vector<double>& reference_v_mps, double max_shift_m) {
  AlignmentResult best;
  best.distance_scale = length_m / lap.measured_length_m;
  const int steps = static_cast<int>(std::floor(max_shift_m));
  std::vector<double> corr(static_cast<std::size_t>(2 * steps + 1));
  // The correlation at the shift of k metres, k in [-steps, steps].
  const auto corr_at = [&corr, steps](int k) -> double& {
    const int slot = k + steps;
    return corr[static_cast<std::size_t>(slot)];
  };
  int best_k = 0;
  for (int k = -steps; k <= steps; ++k) {
    const double c =
        correlation_at(lap, best.distance_scale, k, length_m, reference_s_m, reference_v_mps);
    corr_at(k) = c;
    if (k == -steps || c > corr_at(best_k)) best_k = k;
  }
  double shift = best_k;
  if (best_k > -steps && best_k < steps) {
    const double cm = corr_at(best_k - 1);
    const double c0 = corr_at(best_k);
    const double cp = corr_at(best_k + 1);
    const double denom = cm - 2.0 * c0 + cp;
    if (denom < 0.0) shift += std::clamp(0.5 * (cm - cp) / denom, -0.5, 0.5);
  }
  best.shift_m = shift;
  best.correlation =
      correlation_at(lap, best.distance_scale, shift, length_m, reference_s_m, reference_v_mps);
  return best;
}

}  // namespace pitwall::engine::ident
