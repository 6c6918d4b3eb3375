#pragma once
// Shared synthetic data sets and fits for the map tests: grids small enough that a fit takes
// well under a second, fitted once per test executable.
#include <vector>

#include "engine/map/map_fit.hpp"
#include "engine/map/synthetic.hpp"

namespace pitwall::engine::test {

// Shaped like the paper's grids: dense in fuel where races live and on the rising branch.
inline SyntheticGrid test_grid(double noise_s = 0.01) {
  SyntheticGrid g = compact_grid();
  g.noise_s = noise_s;
  return g;
}

inline const SyntheticSurface& surface() {
  static const SyntheticSurface s;
  return s;
}

inline const std::vector<MapPoint>& noisy_points() {
  static const std::vector<MapPoint> pts = synthetic_points(surface(), test_grid());
  return pts;
}

inline const MapFit& noisy_fit() {
  static const MapFit fit = fit_lap_time_map(noisy_points(), MapFitOptions{});
  return fit;
}

}  // namespace pitwall::engine::test
