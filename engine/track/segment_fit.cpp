#include "engine/track/segment_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/track/resample.hpp"

namespace pitwall::engine::track {
namespace {

// Rounds to a decimal quantum (per_unit = 1000 for 1 mm): dividing the rounded integer gives the
// double nearest to the decimal, so the JSON shows the short number and reads back identically.
double round_to(double v, double per_unit) {
  return std::round(v * per_unit) / per_unit;
}

// Weighted least-squares line through the samples added so far, in a coordinate u local to the
// piece's end so that the sums stay well conditioned.
struct LineSums {
  double w = 0.0, wu = 0.0, wuu = 0.0, wk = 0.0, wuk = 0.0, wkk = 0.0;
  void add(double weight, double u, double k) {
    w += weight;
    wu += weight * u;
    wuu += weight * u * u;
    wk += weight * k;
    wuk += weight * u * k;
    wkk += weight * k * k;
  }
  // Line k = alpha + beta * u minimising the weighted squares; returns the residual.
  double solve(double& alpha, double& beta) const {
    const double det = w * wuu - wu * wu;
    beta = det > 1e-12 * w * wuu ? (w * wuk - wu * wk) / det : 0.0;
    alpha = (wk - beta * wu) / w;
    return std::max(0.0, wkk - alpha * wk - beta * wuk);
  }
};

// Fitting weights: relative error with a floor, emphasised near each corner's peak.
std::vector<double> fit_weights(const std::vector<double>& cells, double h,
                                const FitOptions& options) {
  const long n = static_cast<long>(cells.size());
  const long half = static_cast<long>(std::max(1.0, std::round(options.apex_half_width_m / h)));
  std::vector<double> weight(cells.size());
  for (long i = 0; i < n; ++i) {
    const double k = std::abs(cells[static_cast<std::size_t>(i)]);
    double peak = 0.0;
    for (long d = -half; d <= half; ++d) {
      peak = std::max(peak, std::abs(cells[static_cast<std::size_t>(((i + d) % n + n) % n)]));
    }
    const double scale = k + options.curvature_floor_per_m;
    const double closeness = peak > 0.0 ? std::pow(k / peak, 8.0) : 0.0;
    weight[static_cast<std::size_t>(i)] =
        h / (scale * scale) * (1.0 + options.apex_weight * closeness);
  }
  return weight;
}

}  // namespace

std::vector<Segment> fit_segments(const std::vector<double>& cells, double length_m,
                                  const FitOptions& options) {
  const std::size_t n = cells.size();
  const double h = length_m / static_cast<double>(n);
  const std::vector<double> weight = fit_weights(cells, h, options);

  // best[b]: least cost of cutting cells [0, b); from[b]: where its last piece starts. For each
  // end b the sums are rebuilt backwards from b, in coordinates local to b (well conditioned).
  std::vector<double> best(n + 1, std::numeric_limits<double>::infinity());
  std::vector<std::size_t> from(n + 1, 0);
  best[0] = 0.0;
  for (std::size_t b = 1; b <= n; ++b) {
    LineSums sums;
    for (std::size_t a = b; a-- > 0;) {
      const double u = (static_cast<double>(a) + 0.5 - static_cast<double>(b)) * h;
      sums.add(weight[a], u, cells[a]);
      double alpha = 0.0, beta = 0.0;
      const double cost = best[a] + sums.solve(alpha, beta) + options.segment_cost_m;
      if (cost < best[b]) {
        best[b] = cost;
        from[b] = a;
      }
    }
  }
  std::vector<std::size_t> cuts{n};
  while (cuts.back() != 0) cuts.push_back(from[cuts.back()]);
  std::reverse(cuts.begin(), cuts.end());

  std::vector<Segment> segments;
  for (std::size_t p = 0; p + 1 < cuts.size(); ++p) {
    const std::size_t a = cuts[p], b = cuts[p + 1];
    LineSums sums;
    double k_sum = 0.0;
    for (std::size_t i = a; i < b; ++i) {
      sums.add(weight[i], (static_cast<double>(i) + 0.5 - static_cast<double>(b)) * h, cells[i]);
      k_sum += cells[i];
    }
    double alpha = 0.0, beta = 0.0;
    sums.solve(alpha, beta);
    const double k_end = alpha;
    const double k_start = alpha + beta * (static_cast<double>(a) - static_cast<double>(b)) * h;
    const double k_max = std::max(std::abs(k_start), std::abs(k_end));

    Segment seg;
    const double s_from = round_to(static_cast<double>(a) * h, 1e1);
    const double s_to =
        b == n ? round_to(length_m, 1e3) : round_to(static_cast<double>(b) * h, 1e1);
    seg.length_m = round_to(s_to - s_from, 1e3);
    if (k_max <= options.straight_max_curvature_per_m &&
        std::abs(k_sum * h) <= options.straight_max_heading_rad) {
      seg.kind = SegmentKind::kStraight;
    } else if (std::abs(k_end - k_start) <= options.arc_max_relative_change * k_max) {
      const double mean = sums.wk / sums.w;
      const double radius = round_to(1.0 / std::abs(mean), 1e2);
      seg.kind = SegmentKind::kArc;
      seg.curvature_start_per_m = seg.curvature_end_per_m = std::copysign(1.0 / radius, mean);
    } else {
      seg.kind = SegmentKind::kClothoid;
      seg.curvature_start_per_m = round_to(k_start, 1e6);
      seg.curvature_end_per_m = round_to(k_end, 1e6);
    }
    segments.push_back(seg);
  }
  return segments;
}

FitQuality fit_quality(const std::vector<double>& cells, double length_m,
                       const std::vector<Segment>& segments, double curvature_floor_per_m) {
  std::vector<double> knots, k_start, k_end;
  double s = 0.0;
  for (const auto& seg : segments) {
    knots.push_back(s);
    k_start.push_back(seg.curvature_start_per_m);
    k_end.push_back(seg.curvature_end_per_m);
    s += seg.length_m;
  }
  const PeriodicPiecewiseLinear fitted(knots, k_start, k_end, s);
  const std::size_t n = cells.size();
  const double h = length_m / static_cast<double>(n);
  FitQuality q;
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = static_cast<double>(i) * h, b = a + h;
    const double f = fitted.mean(std::min(a, s), std::min(b, s));
    const double err = f - cells[i];
    const double rel = err / (std::abs(cells[i]) + curvature_floor_per_m);
    sum_sq += rel * rel;
    q.max_abs_error_per_m = std::max(q.max_abs_error_per_m, std::abs(err));
    q.heading_change_profile_rad += cells[i] * h;
  }
  q.rms_relative_error = std::sqrt(sum_sq / static_cast<double>(n));
  q.heading_change_segments_rad = fitted.integral(s);
  return q;
}

}  // namespace pitwall::engine::track
