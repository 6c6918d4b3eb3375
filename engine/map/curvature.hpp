#pragma once
// How T_nom bends in ΔE_b (the race plan's lever): Problem 1 follows the sign of
// d2T_nom/dΔE_b^2, and a map that is concave in ΔE_b between its data makes alternating
// charge and discharge laps optimal (docs/maps.md). This report samples the exact second
// derivative of max{N1, N2} (the active network's) densely in ΔE_b, at the (ΔE_f, m) of the
// data's lines in a fuel window, over the data's ΔE_b range.
#include <cstddef>
#include <vector>

#include "engine/map/lap_time_map.hpp"
#include "engine/map/map_point.hpp"

namespace pitwall::engine {

struct BatteryCurvatureOptions {
  double fuel_lo_j = 0.0;  // lines with ΔE_f in [fuel_lo_j, fuel_hi_j]
  double fuel_hi_j = 0.0;
  int samples = 241;  // values of ΔE_b per line, evenly over the data's ΔE_b range
};

struct BatteryCurvatureReport {
  std::size_t lines = 0;     // (ΔE_f, m) of the data in the window
  std::size_t samples = 0;   // evaluations
  std::size_t negative = 0;  // of which with d2T_nom/dΔE_b^2 < 0
  double min_s_per_j2 = 0.0;
  double fuel_j = 0.0;  // where the minimum is
  double battery_delta_j = 0.0;
  double mass_kg = 0.0;
};

// `points`: the nominal data (not-ok and battery-limit points are ignored).
BatteryCurvatureReport battery_curvature(const LapTimeMap& map, const std::vector<MapPoint>& points,
                                         const BatteryCurvatureOptions& options);

}  // namespace pitwall::engine
