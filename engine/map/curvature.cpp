#include "engine/map/curvature.hpp"

#include <algorithm>
#include <limits>
#include <set>
#include <utility>

namespace pitwall::engine {

BatteryCurvatureReport battery_curvature(const LapTimeMap& map, const std::vector<MapPoint>& points,
                                         const BatteryCurvatureOptions& options) {
  std::set<std::pair<double, double>> lines;  // (ΔE_f, m)
  double b_lo = std::numeric_limits<double>::infinity();
  double b_hi = -b_lo;
  for (const MapPoint& p : points) {
    if (!p.is_lap() || !p.nominal) continue;
    b_lo = std::min(b_lo, p.battery_delta_j);
    b_hi = std::max(b_hi, p.battery_delta_j);
    if (p.fuel_j >= options.fuel_lo_j && p.fuel_j <= options.fuel_hi_j)
      lines.insert({p.fuel_j, p.mass_kg});
  }
  BatteryCurvatureReport r;
  r.lines = lines.size();
  if (lines.empty() || !(b_hi > b_lo)) return r;
  const int n = std::max(options.samples, 2);
  r.min_s_per_j2 = std::numeric_limits<double>::infinity();
  for (const auto& [fuel, mass] : lines) {
    for (int k = 0; k < n; ++k) {
      const double b = b_lo + (b_hi - b_lo) * static_cast<double>(k) / static_cast<double>(n - 1);
      const MapEval e = evaluate_map(map, {fuel, b, mass, 0.0});
      const double c = e.nominal.hessian(1, 1);  // the active network's, as the NLP sees it
      ++r.samples;
      r.negative += c < 0.0 ? 1 : 0;
      if (c < r.min_s_per_j2) {
        r.min_s_per_j2 = c;
        r.fuel_j = fuel;
        r.battery_delta_j = b;
        r.mass_kg = mass;
      }
    }
  }
  return r;
}

}  // namespace pitwall::engine
