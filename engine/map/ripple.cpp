#include "engine/map/ripple.hpp"

#include <algorithm>
#include <cmath>

#include "engine/map/branches.hpp"
#include "engine/model/error.hpp"

namespace pitwall::engine {

RippleReport check_ripples(const NominalFunction& t_nom, const std::vector<MapPoint>& points,
                           const RippleCheckOptions& o) {
  if (!(o.nominal_fuel_j > 0.0))
    throw InputError("nominal_fuel_j", "the nominal fuel energy per lap must be positive", "> 0");
  if (!(o.lo_fraction < o.hi_fraction) || o.samples < 3)
    throw InputError("ripple window", "needs lo_fraction < hi_fraction and >= 3 samples");
  std::vector<MapPoint> nominal;
  for (const MapPoint& p : points)
    if (p.is_lap() && p.nominal) nominal.push_back(p);
  RippleReport report;
  for (const auto& line : constant_lines(nominal, std::max<std::size_t>(o.min_line_points, 3))) {
    const double db = nominal[line.front()].battery_delta_j;
    const double m = nominal[line.front()].mass_kg;
    // Window within the data of the line (the check does not extrapolate).
    const double lo = std::max(o.lo_fraction * o.nominal_fuel_j, nominal[line.front()].fuel_j);
    const double hi = std::min(o.hi_fraction * o.nominal_fuel_j, nominal[line.back()].fuel_j);
    if (!(hi > lo)) continue;
    ++report.lines_checked;
    // Local minima of the data on the whole line, with the spacing to their farther neighbour.
    std::vector<std::pair<double, double>> data_minima;
    for (std::size_t k = 1; k + 1 < line.size(); ++k) {
      const MapPoint& a = nominal[line[k - 1]];
      const MapPoint& b = nominal[line[k]];
      const MapPoint& c = nominal[line[k + 1]];
      if (b.lap_time_s < a.lap_time_s && b.lap_time_s < c.lap_time_s)
        data_minima.emplace_back(b.fuel_j, std::max(b.fuel_j - a.fuel_j, c.fuel_j - b.fuel_j));
    }
    // The line's lowest data point (its kink); the fit's lowest minimum in the window is the
    // data's when that point lies in the window, however far noise moved it along a flat bottom.
    std::size_t lowest = line.front();
    for (std::size_t i : line)
      if (nominal[i].lap_time_s < nominal[lowest].lap_time_s) lowest = i;
    const bool kink_in_window = nominal[lowest].fuel_j >= lo && nominal[lowest].fuel_j <= hi;
    const std::size_t first_minimum = report.minima.size();
    const auto n = static_cast<std::size_t>(o.samples);
    std::vector<double> f(n), v(n);
    for (std::size_t i = 0; i < n; ++i) {
      f[i] = lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1);
      v[i] = t_nom(f[i], db, m);
    }
    for (std::size_t i = 1; i + 1 < n; ++i) {
      if (!(v[i] < v[i - 1])) continue;
      // A flat bottom counts once, at its first sample.
      std::size_t j = i;
      while (j + 1 < n && v[j + 1] == v[i]) ++j;
      if (j + 1 >= n || !(v[j + 1] > v[i])) continue;
      // Depth (topographic prominence within the window): the lower of the highest values
      // reached on each side before the fit drops below this minimum again.
      double left = v[i];
      for (std::size_t k = i; k-- > 0 && v[k] >= v[i];) left = std::max(left, v[k]);
      double right = v[i];
      for (std::size_t k = j + 1; k < n && v[k] >= v[i]; ++k) right = std::max(right, v[k]);
      const double depth = std::min(left, right) - v[i];
      if (depth <= o.depth_tolerance_s) continue;
      RippleMinimum rm{f[i], db, m, depth, false};
      rm.value_s = v[i];
      for (const auto& [fd, half] : data_minima)
        if (std::abs(fd - f[i]) <= o.explain_spacings * half) rm.explained = true;
      report.minima.push_back(rm);
    }
    if (kink_in_window && report.minima.size() > first_minimum) {
      auto deepest = report.minima.begin() + static_cast<std::ptrdiff_t>(first_minimum);
      for (auto it = deepest; it != report.minima.end(); ++it)
        if (it->value_s < deepest->value_s) deepest = it;
      deepest->explained = true;
    }
    for (std::size_t k = first_minimum; k < report.minima.size(); ++k)
      if (!report.minima[k].explained) {
        ++report.unexplained;
        report.max_unexplained_depth_s =
            std::max(report.max_unexplained_depth_s, report.minima[k].depth_s);
      }
  }
  return report;
}

RippleReport check_ripples(const LapTimeMap& map, const std::vector<MapPoint>& points,
                           const RippleCheckOptions& options) {
  return check_ripples(
      [&map](double f, double b, double m) { return nominal_lap_time_s(map, f, b, m); }, points,
      options);
}

}  // namespace pitwall::engine
