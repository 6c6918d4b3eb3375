#pragma once
// A known, lap-time-like surface and grids of points on it, for testing and benchmarking the map
// fit without solving laps. Shaped like the paper's data (Figs. 7-10): lap time falls with fuel
// down to a kink a few percent above the nominal fuel energy and rises steeply past it, falls
// with battery discharge, rises linearly with mass; the battery bounds add a penalty at low
// (lower bound) and high (upper bound) initial battery energy.
#include <cstdint>
#include <vector>

#include "engine/map/map_point.hpp"

namespace pitwall::engine {

struct SyntheticSurface {
  double nominal_fuel_j = 75e6;  // 100 % fuel energy per lap
  double battery_max_j = 4e6;    // usable battery window [0, battery_max_j]

  double kink_fuel_j(double battery_delta_j, double mass_kg) const;
  double nominal_s(double fuel_j, double battery_delta_j, double mass_kg) const;
  // d nominal_s / d(ΔE_f, ΔE_b, m) in SI units (s/J, s/J, s/kg), analytic; at the kink (where
  // the surface has one) the falling branch's.
  Eigen::Vector3d nominal_gradient(double fuel_j, double battery_delta_j, double mass_kg) const;
  // d lap_time_s / d(ΔE_f, ΔE_b, m): nominal_gradient plus the active bound penalty's dΔE_b.
  Eigen::Vector3d lap_gradient(const MapInput& in) const;
  double lower_penalty_s(double battery_delta_j, double battery_init_j) const;
  double upper_penalty_s(double battery_delta_j, double battery_init_j) const;
  double lap_time_s(const MapInput& in) const;
  // E_b,init for which the lap's end energy stays within the window.
  bool feasible(double battery_delta_j, double battery_init_j) const;
};

struct SyntheticGrid {
  double fuel_lo_fraction = 0.80;
  double fuel_hi_fraction = 1.08;
  int fuel = 21;        // uniform values over [lo, hi] * nominal
  int fuel_dense = 10;  // extra values in [dense_lo, dense_hi] * nominal, where races live
  double fuel_dense_lo_fraction = 0.95;
  double fuel_dense_hi_fraction = 1.05;
  double battery_delta_lo_j = -2e6;
  double battery_delta_hi_j = 2e6;
  int battery_delta = 7;
  double mass_lo_kg = 700.0;
  double mass_hi_kg = 800.0;
  int mass = 5;
  // Battery-limit data: battery_delta x battery_init (feasible only) x lines of (ΔE_f, m).
  int battery_init = 13;  // uniform over [0, battery_max_j]
  int battery_fuel = 3;   // uniform ΔE_f over [0.90, 1.04] * nominal
  int battery_mass = 2;   // uniform m over [mass_lo, mass_hi]
  double noise_s = 0.01;  // Gaussian noise on every lap time
  // true: every point carries the surface's exact gradient (MapPoint::gradient), as a lap
  // solve's sensitivities do; the noise is on lap times only.
  bool gradients = false;
  std::uint64_t seed = 7;
};

// The compact grid the tests, the benchmarks and the service's synthetic maps fit: shaped like
// the paper's grids, dense in fuel where races live and on the rising branch (13 values over
// 0.80-1.10 of nominal, 13 more over 0.95-1.10), at a tenth of their size. Callers set the mass
// range and noise their case needs.
inline SyntheticGrid compact_grid() {
  SyntheticGrid g;
  g.fuel = 13;
  g.fuel_hi_fraction = 1.10;
  g.fuel_dense = 13;
  g.fuel_dense_hi_fraction = 1.10;
  g.battery_init = 11;
  g.battery_fuel = 2;
  g.battery_mass = 2;
  return g;
}

// Nominal points first (grid order fuel fastest, then ΔE_b, then m), then battery-limit points.
std::vector<MapPoint> synthetic_points(const SyntheticSurface& surface, const SyntheticGrid& grid);

}  // namespace pitwall::engine
