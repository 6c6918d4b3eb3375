#include "engine/map/branches.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <utility>

namespace pitwall::engine {

namespace {

struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-INFINITY);
};

Eigen::Vector3d features(const MapPoint& p) {
  return {p.fuel_j, p.battery_delta_j, p.mass_kg};
}

Box box_of(const std::vector<MapPoint>& points) {
  Box b;
  for (const MapPoint& p : points) {
    b.lo = b.lo.cwiseMin(features(p));
    b.hi = b.hi.cwiseMax(features(p));
  }
  return b;
}

long long quantise(double v, double lo, double width) {
  return width > 0.0 ? std::llround((v - lo) / (1e-6 * width)) : 0;
}

}  // namespace

std::vector<std::vector<std::size_t>> constant_lines(const std::vector<MapPoint>& points,
                                                     std::size_t min_points) {
  const Box b = box_of(points);
  const Eigen::Vector3d w = b.hi - b.lo;
  std::map<std::pair<long long, long long>, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto key = std::make_pair(quantise(points[i].battery_delta_j, b.lo(1), w(1)),
                                    quantise(points[i].mass_kg, b.lo(2), w(2)));
    groups[key].push_back(i);
  }
  std::vector<std::vector<std::size_t>> lines;
  for (auto& [key, idx] : groups) {
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t c) {
      return points[a].fuel_j < points[c].fuel_j;
    });
    std::size_t distinct = idx.empty() ? 0 : 1;
    for (std::size_t k = 1; k < idx.size(); ++k)
      if (points[idx[k]].fuel_j != points[idx[k - 1]].fuel_j) ++distinct;
    if (distinct >= min_points) lines.push_back(std::move(idx));
  }
  return lines;
}

namespace {

// dT/dΔE_f of the least-squares plane through the k nearest neighbours of point i.
double local_fuel_slope(const std::vector<MapPoint>& points, std::size_t i, int k,
                        const Eigen::Vector3d& scale) {
  const Eigen::Vector3d xi = features(points[i]).cwiseQuotient(scale);
  std::vector<std::pair<double, std::size_t>> dist;
  dist.reserve(points.size());
  for (std::size_t j = 0; j < points.size(); ++j)
    if (j != i && !points[j].lower_bound)
      dist.emplace_back((features(points[j]).cwiseQuotient(scale) - xi).squaredNorm(), j);
  const std::size_t kk = std::min<std::size_t>(static_cast<std::size_t>(k), dist.size());
  std::partial_sort(dist.begin(), dist.begin() + static_cast<std::ptrdiff_t>(kk), dist.end());
  Eigen::MatrixXd a(static_cast<Eigen::Index>(kk) + 1, 4);
  Eigen::VectorXd t(static_cast<Eigen::Index>(kk) + 1);
  a.row(0) << 1.0, 0.0, 0.0, 0.0;
  t(0) = points[i].lap_time_s;
  for (std::size_t r = 0; r < kk; ++r) {
    const std::size_t j = dist[r].second;
    const Eigen::Vector3d d = features(points[j]).cwiseQuotient(scale) - xi;
    a.row(static_cast<Eigen::Index>(r) + 1) << 1.0, d.transpose();
    t(static_cast<Eigen::Index>(r) + 1) = points[j].lap_time_s;
  }
  const Eigen::VectorXd g = a.colPivHouseholderQr().solve(t);
  return g(1);  // sign is all that matters; scaled units
}

// An estimate from above of the kink lap time min_f T(f, ΔE_b, m) at point i's (ΔE_b, m): the
// least first-order transport T_j + dT/dΔE_b,j (ΔE_b - ΔE_b,j) + dT/dm_j (m - m_j) of the
// `k` falling-branch points j with a gradient nearest in (ΔE_b, m) (scaled to the data range).
// Each transport estimates T(f_j, ΔE_b, m) >= the kink's lap time there, so the least of them is
// still an over-estimate (to first order): a floor derived from it floors fewer points than the
// true kink's would. NaN when no such point exists.
double kink_estimate(const std::vector<MapPoint>& points, const std::vector<Branch>& branch,
                     std::size_t i, int k, const Eigen::Vector3d& scale) {
  const MapPoint& p = points[i];
  std::vector<std::pair<double, std::size_t>> dist;
  for (std::size_t j = 0; j < points.size(); ++j) {
    const MapPoint& q = points[j];
    if (j == i || !q.is_lap() || !q.has_gradient || !on_falling(branch[j])) continue;
    const double db = (q.battery_delta_j - p.battery_delta_j) / scale(1);
    const double dm = (q.mass_kg - p.mass_kg) / scale(2);
    dist.emplace_back(db * db + dm * dm, j);
  }
  const std::size_t kk =
      std::min<std::size_t>(static_cast<std::size_t>(std::max(k, 1)), dist.size());
  std::partial_sort(dist.begin(), dist.begin() + static_cast<std::ptrdiff_t>(kk), dist.end());
  double best = NAN;
  for (std::size_t r = 0; r < kk; ++r) {
    const MapPoint& q = points[dist[r].second];
    const double t = q.lap_time_s + q.gradient(1) * (p.battery_delta_j - q.battery_delta_j) +
                     q.gradient(2) * (p.mass_kg - q.mass_kg);
    if (std::isnan(best) || t < best) best = t;
  }
  return best;
}

}  // namespace

BranchAssignment assign_branches(const std::vector<MapPoint>& points,
                                 const BranchOptions& options) {
  BranchAssignment out;
  out.branch.assign(points.size(), Branch::kBoth);
  out.far_floor_s.assign(points.size(), NAN);
  std::vector<bool> assigned(points.size(), false);
  const auto lines =
      constant_lines(points, static_cast<std::size_t>(std::max(options.min_line_points, 2)));
  for (const auto& line : lines) {
    std::optional<std::size_t> best;  // the kink: the line's fastest solved lap
    for (std::size_t i : line)
      if (!points[i].lower_bound && (!best || points[i].lap_time_s < points[*best].lap_time_s))
        best = i;
    if (!best) continue;  // bounds only: assigned below like points off a line
    const double kink_j = points[*best].fuel_j;
    const double floor_s = points[*best].lap_time_s + options.far_rising_cap_s;
    for (std::size_t i : line) {
      const double f = points[i].fuel_j;
      out.branch[i] = f <= kink_j ? Branch::kFalling : Branch::kRising;
      assigned[i] = true;
      if (points[i].lower_bound) {
        out.far_floor_s[i] = options.far_rising_cap_s > 0.0
                                 ? std::min(floor_s, points[i].lap_time_s)
                                 : points[i].lap_time_s;
        ++out.far;
      } else if (f > kink_j && options.far_rising_cap_s > 0.0 && points[i].lap_time_s > floor_s) {
        out.far_floor_s[i] = floor_s;
        ++out.far;
      }
    }
    ++out.lines;
    out.on_lines += line.size();
  }
  const Box b = box_of(points);
  Eigen::Vector3d scale = b.hi - b.lo;
  for (int d = 0; d < 3; ++d)
    if (!(scale(d) > 0.0)) scale(d) = 1.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (assigned[i]) continue;
    if (points[i].lower_bound) {  // a bound up a line without a solved lap: held above it
      out.branch[i] = Branch::kRising;
      out.far_floor_s[i] = points[i].lap_time_s;
      ++out.far;
      continue;
    }
    // The lap solver's own dT/dΔE_f (the fuel multiplier) is exact where a neighbours' plane
    // may straddle the kink.
    const bool own = points[i].has_gradient;
    const double slope =
        own ? points[i].gradient(0) : local_fuel_slope(points, i, options.neighbours, scale);
    out.branch[i] = slope < 0.0 ? Branch::kFalling : slope > 0.0 ? Branch::kRising : Branch::kBoth;
    ++out.by_slope;
    out.by_gradient += own ? 1 : 0;
  }
  // Far rising points off the lines: as on a line, but against an estimate of the kink's lap
  // time transported from the falling neighbours' gradients (kink_estimate). A bound is held at
  // the lower of its bound and that floor, as on a line.
  if (options.far_rising_cap_s > 0.0) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (assigned[i] || out.branch[i] != Branch::kRising) continue;
      const double kink_s = kink_estimate(points, out.branch, i, options.neighbours, scale);
      if (std::isnan(kink_s)) continue;
      const double floor_s = kink_s + options.far_rising_cap_s;
      if (points[i].lower_bound) {
        out.far_floor_s[i] = std::min(out.far_floor_s[i], floor_s);
      } else if (points[i].lap_time_s > floor_s) {
        out.far_floor_s[i] = floor_s;
        ++out.far;
      }
    }
  }
  return out;
}

}  // namespace pitwall::engine
