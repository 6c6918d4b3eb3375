#include "engine/track/curvature.hpp"

#include <algorithm>
#include <cmath>

namespace pitwall::engine::track {
namespace {

// Arc length of point i + offset measured from point 0 on the unrolled loop (offset may make
// the index leave [0, n), in which case it wraps and adds or removes whole laps).
double unrolled_s(const std::vector<double>& s_m, double period_m, long index) {
  const long n = static_cast<long>(s_m.size());
  long laps = index >= 0 ? index / n : -((-index + n - 1) / n);
  const long j = index - laps * n;
  return s_m[static_cast<std::size_t>(j)] + static_cast<double>(laps) * period_m;
}

}  // namespace

std::vector<double> menger_curvature_closed(const std::vector<double>& x_m,
                                            const std::vector<double>& y_m) {
  const std::size_t n = x_m.size();
  std::vector<double> k(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = (i + n - 1) % n;
    const std::size_t c = (i + 1) % n;
    const double abx = x_m[i] - x_m[a], aby = y_m[i] - y_m[a];
    const double bcx = x_m[c] - x_m[i], bcy = y_m[c] - y_m[i];
    const double acx = x_m[c] - x_m[a], acy = y_m[c] - y_m[a];
    const double cross = abx * bcy - aby * bcx;  // twice the signed triangle area
    const double sides = std::hypot(abx, aby) * std::hypot(bcx, bcy) * std::hypot(acx, acy);
    k[i] = sides > 0.0 ? 2.0 * cross / sides : 0.0;
  }
  return k;
}

std::vector<double> periodic_median(const std::vector<double>& values, std::size_t half_window) {
  const std::size_t n = values.size();
  if (half_window == 0 || n == 0) return values;
  half_window = std::min(half_window, (n - 1) / 2);
  std::vector<double> out(n), window(2 * half_window + 1);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t w = 0; w < window.size(); ++w) {
      window[w] = values[(i + n - half_window + w) % n];
    }
    const auto mid = window.begin() + static_cast<long>(half_window);
    std::nth_element(window.begin(), mid, window.end());
    out[i] = *mid;
  }
  return out;
}

std::vector<double> periodic_gaussian(const std::vector<double>& s_m,
                                      const std::vector<double>& values, double period_m,
                                      double sigma_m) {
  const std::size_t n = values.size();
  if (!(sigma_m > 0.0) || n < 3) return values;
  const long ln = static_cast<long>(n);
  // The path length each point stands for (half the distance to each neighbour), so that
  // unevenly spaced points are weighted by the stretch of line they describe.
  std::vector<double> measure(n);
  for (long i = 0; i < ln; ++i) {
    measure[static_cast<std::size_t>(i)] =
        0.5 * (unrolled_s(s_m, period_m, i + 1) - unrolled_s(s_m, period_m, i - 1));
  }
  const double reach = std::min(4.0 * sigma_m, 0.5 * period_m);
  std::vector<double> out(n);
  for (long i = 0; i < ln; ++i) {
    const double si = s_m[static_cast<std::size_t>(i)];
    double sum = 0.0, weight = 0.0;
    const auto add = [&](long j) {
      const double ds = unrolled_s(s_m, period_m, j) - si;
      const std::size_t jj = static_cast<std::size_t>(((j % ln) + ln) % ln);
      const double w = std::exp(-0.5 * (ds / sigma_m) * (ds / sigma_m)) * measure[jj];
      sum += w * values[jj];
      weight += w;
      return std::abs(ds);
    };
    add(i);
    for (long m = 1; m <= (ln - 1) / 2; ++m) {
      const double forward = add(i + m);
      const double backward = add(i - m);
      if (forward > reach && backward > reach) break;
    }
    out[static_cast<std::size_t>(i)] = sum / weight;
  }
  return out;
}

std::vector<double> smoothed_curvature(const std::vector<double>& x_m,
                                       const std::vector<double>& y_m,
                                       const std::vector<double>& s_m, double period_m,
                                       const CurvatureOptions& options) {
  std::vector<double> k = menger_curvature_closed(x_m, y_m);
  if (options.median_half_width_m > 0.0 && !s_m.empty()) {
    const double mean_spacing = period_m / static_cast<double>(s_m.size());
    const double points = std::round(options.median_half_width_m / mean_spacing);
    k = periodic_median(k, static_cast<std::size_t>(std::max(points, 1.0)));
  }
  return periodic_gaussian(s_m, k, period_m, options.gaussian_sigma_m);
}

}  // namespace pitwall::engine::track
