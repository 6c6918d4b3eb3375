#include "engine/qss/speed_profile.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pitwall::engine::qss {
namespace {

// Converged when a whole forward + backward pair lowers no sample by more than this.
constexpr double kTolerance_mps = 1e-10;
constexpr int kMaxSweeps = 500;

}  // namespace

double speed_bound_mps(const PointMass& car, const std::vector<StepGeometry>& steps) {
  double slope = 0.0;
  double drag = 1.0;  // the least drag of the lap (Straight Mode), for an upper bound
  for (const auto& g : steps) {
    slope = std::min(slope, g.slope_rad);
    drag = std::min(drag, g.drag_factor);
  }
  // Net force at full power on a straight with that slope; negative past the equilibrium.
  auto net = [&](double v) {
    return car.drive_force_max_n(v, 0.0) - car.drag_force_n(v, 0.0, slope, drag);
  };
  double hi = 10.0;
  while (net(hi) > 0.0) {
    hi *= 2.0;
    if (hi > 1e5) throw std::runtime_error("qss: no finite top speed (drag never balances power)");
  }
  double lo = 0.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (net(mid) > 0.0 ? lo : hi) = mid;
  }
  return hi;
}

SpeedProfile periodic_speed_profile(const PointMass& car, const std::vector<StepGeometry>& steps,
                                    const std::vector<double>& cap_mps) {
  const std::size_t n = cap_mps.size();
  SpeedProfile out;
  out.v_mps = cap_mps;
  // Start both sweeps at the slowest sample: there the speed is known best, so one pair of
  // sweeps usually settles the whole lap.
  const std::size_t start =
      static_cast<std::size_t>(std::min_element(cap_mps.begin(), cap_mps.end()) - cap_mps.begin());
  auto& v = out.v_mps;
  // Every update only lowers v, and the fastest feasible profile is a lower bound of all
  // iterates, so the sweeps converge to it (the largest fixed point).
  for (out.sweeps = 1; out.sweeps <= kMaxSweeps; ++out.sweeps) {
    double change = 0.0;
    for (std::size_t k = 0; k < n; ++k) {  // forward: acceleration limit
      const std::size_t i = (start + k) % n;
      const std::size_t j = (i + 1) % n;
      const double reach = car.accelerate(v[i], steps[i]);
      if (reach < v[j]) {
        change = std::max(change, v[j] - reach);
        v[j] = reach;
      }
    }
    for (std::size_t k = 0; k < n; ++k) {  // backward: braking limit
      const std::size_t j = (start + n - k) % n;
      const std::size_t i = (j + n - 1) % n;
      const double enter = car.brake_backward(v[j], steps[i]);
      if (enter < v[i]) {
        change = std::max(change, v[i] - enter);
        v[i] = enter;
      }
    }
    if (change <= kTolerance_mps) return out;
  }
  throw std::runtime_error("qss: speed profile did not settle in " + std::to_string(kMaxSweeps) +
                           " sweeps");
}

}  // namespace pitwall::engine::qss
