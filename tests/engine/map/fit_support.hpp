#pragma once
// Shared synthetic data sets and fits for the map tests: grids small enough that a fit takes
// well under a second, fitted once per test executable.
#include <vector>

#include "engine/map/map_fit.hpp"
#include "engine/map/synthetic.hpp"

namespace pitwall::engine::test {

// Shaped like the paper's grids: dense in fuel where races live and on the rising branch.
inline SyntheticGrid test_grid(double noise_s = 0.01) {
  SyntheticGrid g;
  g.fuel = 13;  // 0.80 .. 1.10 of nominal, step 0.025
  g.fuel_hi_fraction = 1.10;
  g.fuel_dense = 13;  // 0.95 .. 1.10, step 0.0125
  g.fuel_dense_hi_fraction = 1.10;
  g.battery_delta = 7;
  g.mass = 5;
  g.battery_init = 11;
  g.battery_fuel = 2;
  g.battery_mass = 2;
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
