#include "engine/map/synthetic.hpp"

#include <algorithm>
#include <cmath>

#include "engine/map/rng.hpp"

namespace pitwall::engine {

namespace {
constexpr double kMJ = 1e6;

std::vector<double> linspace(double lo, double hi, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(n == 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * i / (n - 1));
  return v;
}

// Standard normal from two uniforms (Box-Muller), deterministic on FitRng.
double normal(FitRng& rng) {
  const double u1 = 1.0 - rng.uniform01();
  const double u2 = rng.uniform01();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}
}  // namespace

double SyntheticSurface::kink_fuel_j(double battery_delta_j, double mass_kg) const {
  return nominal_fuel_j * (1.04 + 0.01 * battery_delta_j / (2.0 * kMJ)) + 2e4 * (mass_kg - 750.0);
}

double SyntheticSurface::nominal_s(double fuel_j, double battery_delta_j, double mass_kg) const {
  const double b = battery_delta_j / kMJ;
  const double t0 = 92.0 + 0.55 * b + 0.02 * b * b + 0.035 * (mass_kg - 750.0);
  const double k = kink_fuel_j(battery_delta_j, mass_kg);
  const double ref = 0.24 * nominal_fuel_j;
  if (fuel_j <= k) {
    // Falling branch: more fuel, faster, flattening towards the kink.
    const double d = (k - fuel_j) / ref;
    return t0 + 3.5 * (1.0 + 0.001 * (mass_kg - 750.0)) * d * d * (1.0 + 0.3 * d);
  }
  // Rising branch: burning the surplus costs lap time (Fig. 8).
  const double d = (fuel_j - k) / (0.03 * nominal_fuel_j);
  return t0 + 2.5 * d + 0.5 * d * d;
}

Eigen::Vector3d SyntheticSurface::nominal_gradient(double fuel_j, double battery_delta_j,
                                                   double mass_kg) const {
  const double b = battery_delta_j / kMJ;
  // t0 and the kink's ΔE_f as in nominal_s, and their derivatives in (ΔE_b, m).
  const Eigen::Vector3d dt0(0.0, (0.55 + 0.04 * b) / kMJ, 0.035);
  const Eigen::Vector3d dk(0.0, nominal_fuel_j * 0.01 / (2.0 * kMJ), 2e4);
  const double k = kink_fuel_j(battery_delta_j, mass_kg);
  const Eigen::Vector3d df(1.0, 0.0, 0.0);
  if (fuel_j <= k) {
    const double ref = 0.24 * nominal_fuel_j;
    const double d = (k - fuel_j) / ref;
    const double a = 3.5 * (1.0 + 0.001 * (mass_kg - 750.0));
    const Eigen::Vector3d dd = (dk - df) / ref;
    const Eigen::Vector3d da(0.0, 0.0, 3.5 * 0.001);
    return dt0 + a * (2.0 * d + 0.9 * d * d) * dd + (d * d * (1.0 + 0.3 * d)) * da;
  }
  const double scale = 0.03 * nominal_fuel_j;
  const double d = (fuel_j - k) / scale;
  return dt0 + (2.5 + d) * (df - dk) / scale;
}

Eigen::Vector3d SyntheticSurface::lap_gradient(const MapInput& in) const {
  Eigen::Vector3d g = nominal_gradient(in.fuel_j, in.battery_delta_j, in.mass_kg);
  const double lower = lower_penalty_s(in.battery_delta_j, in.battery_init_j);
  const double upper = upper_penalty_s(in.battery_delta_j, in.battery_init_j);
  if (lower <= 0.0 && upper <= 0.0) return g;
  if (lower >= upper) {
    // s = (threshold - E_b,init) / MJ with threshold = 0.6 MJ + 0.7 max(0, -ΔE_b).
    const double s =
        std::max(0.0, 0.6 * kMJ + 0.7 * std::max(0.0, -in.battery_delta_j) - in.battery_init_j) /
        kMJ;
    const double ds = in.battery_delta_j < 0.0 ? -0.7 / kMJ : 0.0;
    g(1) += (0.12 + 0.08 * s) * ds;
  } else {
    // s = (E_b,init - threshold) / MJ with threshold = 3.4 MJ - 0.8 max(0, ΔE_b).
    const double s =
        std::max(0.0, in.battery_init_j - 3.4 * kMJ + 0.8 * std::max(0.0, in.battery_delta_j)) /
        kMJ;
    const double ds = in.battery_delta_j > 0.0 ? 0.8 / kMJ : 0.0;
    g(1) += (0.3 + 0.2 * s) * ds;
  }
  return g;
}

double SyntheticSurface::lower_penalty_s(double battery_delta_j, double battery_init_j) const {
  const double threshold = 0.6 * kMJ + 0.7 * std::max(0.0, -battery_delta_j);
  const double s = std::max(0.0, threshold - battery_init_j) / kMJ;
  return 0.12 * s + 0.04 * s * s;
}

double SyntheticSurface::upper_penalty_s(double battery_delta_j, double battery_init_j) const {
  const double threshold = 3.4 * kMJ - 0.8 * std::max(0.0, battery_delta_j);
  const double s = std::max(0.0, battery_init_j - threshold) / kMJ;
  return 0.3 * s + 0.1 * s * s;
}

double SyntheticSurface::lap_time_s(const MapInput& in) const {
  return nominal_s(in.fuel_j, in.battery_delta_j, in.mass_kg) +
         std::max(lower_penalty_s(in.battery_delta_j, in.battery_init_j),
                  upper_penalty_s(in.battery_delta_j, in.battery_init_j));
}

bool SyntheticSurface::feasible(double battery_delta_j, double battery_init_j) const {
  const double end = battery_init_j + battery_delta_j;
  return battery_init_j >= 0.0 && battery_init_j <= battery_max_j && end >= -1e-9 &&
         end <= battery_max_j + 1e-9;
}

std::vector<MapPoint> synthetic_points(const SyntheticSurface& s, const SyntheticGrid& g) {
  FitRng rng(g.seed);
  std::vector<double> fuel = linspace(g.fuel_lo_fraction, g.fuel_hi_fraction, g.fuel);
  if (g.fuel_dense > 0) {
    const std::vector<double> dense =
        linspace(g.fuel_dense_lo_fraction, g.fuel_dense_hi_fraction, g.fuel_dense);
    fuel.insert(fuel.end(), dense.begin(), dense.end());
  }
  std::sort(fuel.begin(), fuel.end());
  fuel.erase(std::unique(fuel.begin(), fuel.end(),
                         [](double a, double b) { return std::abs(a - b) < 1e-9; }),
             fuel.end());
  const auto db = linspace(g.battery_delta_lo_j, g.battery_delta_hi_j, g.battery_delta);
  const auto mass = linspace(g.mass_lo_kg, g.mass_hi_kg, g.mass);
  std::vector<MapPoint> out;
  for (double m : mass)
    for (double b : db)
      for (double f : fuel) {
        MapPoint p;
        p.fuel_j = f * s.nominal_fuel_j;
        p.battery_delta_j = b;
        p.mass_kg = m;
        p.battery_init_j = 0.5 * s.battery_max_j;
        p.lap_time_s = s.nominal_s(p.fuel_j, b, m) + g.noise_s * normal(rng);
        p.nominal = true;
        if (g.gradients) {
          p.has_gradient = true;
          p.gradient = s.nominal_gradient(p.fuel_j, b, m);
        }
        out.push_back(p);
      }
  const auto e_init = linspace(0.0, s.battery_max_j, g.battery_init);
  const auto bfuel = linspace(0.90, 1.04, g.battery_fuel);
  const auto bmass = linspace(g.mass_lo_kg, g.mass_hi_kg, g.battery_mass);
  for (double m : bmass)
    for (double f : bfuel)
      for (double b : db)
        for (double e : e_init) {
          if (!s.feasible(b, e)) continue;
          MapPoint p;
          p.fuel_j = f * s.nominal_fuel_j;
          p.battery_delta_j = b;
          p.mass_kg = m;
          p.battery_init_j = e;
          p.lap_time_s = s.lap_time_s({p.fuel_j, b, m, e}) + g.noise_s * normal(rng);
          p.nominal = false;
          if (g.gradients) {
            p.has_gradient = true;
            p.gradient = s.lap_gradient({p.fuel_j, b, m, e});
          }
          out.push_back(p);
        }
  return out;
}

}  // namespace pitwall::engine
