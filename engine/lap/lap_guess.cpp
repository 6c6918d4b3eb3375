#include "engine/lap/lap_guess.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pitwall::engine::lap {
namespace {

constexpr double kMaxSpeedMps = 150.0;  // no F1 car reaches 540 km/h; the power limit binds
constexpr double kSweepTolMps = 1e-9;
constexpr int kMaxSweeps = 200;
constexpr int kBisections = 60;
// Grip usage the guess aims at: a hair inside the ellipses so Ipopt starts strictly feasible.
constexpr double kGuessUsage = 1.0 - 1e-6;

double wheel_power_max_w(const GuessInputs& in) {
  const Car& car = *in.car;
  const double p_e_max =
      physics::engine_power_from_flows_w(car, in.fuel_power_max_w, in.r_wg * in.fuel_power_max_w);
  return car.c_s * (p_e_max + in.deploy_max_w);
}

// The interval's force within the envelope at both of its nodes and at its mean speed. The
// NLP checks the mean speed and each node with the mean of its two intervals' forces
// (lap_pieces.hpp); a force feasible at both nodes makes every node check pass too, because
// the usage is convex in the force.
bool grip_ok(const GuessInputs& in, const IntervalGeometry& g, double v0, double v1, double f) {
  const Car& car = *in.car;
  const double m = in.mass_kg;
  return grip_usage(car, f, v0, g.curvature0_per_m, m, g.downforce0_factor) <= kGuessUsage &&
         grip_usage(car, f, v1, g.curvature1_per_m, m, g.downforce1_factor) <= kGuessUsage &&
         grip_usage(car, f, 0.5 * (v0 + v1), g.mean_curvature_per_m(), m, g.downforce_factor) <=
             kGuessUsage;
}

// Can the car accelerate from v0 to v1 over interval g (grip, power)?
bool can_accelerate(const GuessInputs& in, const IntervalGeometry& g, double v0, double v1,
                    double wheel_power_w) {
  const double f = propulsive_force_n(*in.car, g, v0, v1, in.mass_kg);
  if (f <= 0.0) return true;
  if (f * 0.5 * (v0 + v1) > wheel_power_w) return false;
  return grip_ok(in, g, v0, v1, f);
}

// Can the car brake from v0 to v1 (grip)?
bool can_brake(const GuessInputs& in, const IntervalGeometry& g, double v0, double v1) {
  const double f = propulsive_force_n(*in.car, g, v0, v1, in.mass_kg);
  if (f >= 0.0) return true;
  return grip_ok(in, g, v0, v1, f);
}

// Largest x in [lo, hi] with ok(x), given ok(lo) (the feasible sets are intervals [0, x*]).
template <typename Ok>
double largest_feasible(double lo, double hi, Ok ok) {
  if (ok(hi)) return hi;
  for (int k = 0; k < kBisections; ++k) {
    const double mid = 0.5 * (lo + hi);
    (ok(mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

double lateral_cap_mps(const Car& car, double curvature_per_m, double mass_kg, double downforce) {
  const double v = physics::lateral_speed_limit_mps(car, curvature_per_m, mass_kg, downforce);
  if (!std::isfinite(v)) return kMaxSpeedMps;
  // (F_lat / F_lat,max)^2 <= kGuessUsage: bisect below the exact limit.
  auto ok = [&](double u) {
    return lateral_usage(car, u, curvature_per_m, mass_kg, downforce) <= kGuessUsage;
  };
  return std::min(kMaxSpeedMps, largest_feasible(0.0, v, ok));
}

Guess make_initial_guess(const GuessInputs& in) {
  const auto& geo = *in.geometry;
  const int n = static_cast<int>(geo.size());
  const Car& car = *in.car;
  const double wheel_max = wheel_power_max_w(in);

  std::vector<double> cap(n);
  for (int j = 0; j < n; ++j) {
    cap[j] = std::min(in.v_cap_mps[j], lateral_cap_mps(car, geo[j].curvature0_per_m, in.mass_kg,
                                                       geo[j].downforce0_factor));
  }
  Guess out;
  std::vector<double>& v = out.v_mps;
  v = cap;
  const int start = static_cast<int>(std::min_element(cap.begin(), cap.end()) - cap.begin());
  for (out.sweeps = 1; out.sweeps <= kMaxSweeps; ++out.sweeps) {
    double change = 0.0;
    for (int k = 0; k < n; ++k) {  // forward: traction and power
      const int i = (start + k) % n, j = (i + 1) % n;
      const double hi = v[j];
      const double reach = largest_feasible(0.5 * std::min(v[i], hi), hi, [&](double u) {
        return can_accelerate(in, geo[i], v[i], u, wheel_max);
      });
      if (reach < v[j]) {
        change = std::max(change, v[j] - reach);
        v[j] = reach;
      }
    }
    for (int k = 0; k < n; ++k) {  // backward: braking
      const int j = (start + n - k) % n, i = (j + n - 1) % n;
      const double hi = v[i];
      const double enter = largest_feasible(
          0.5 * std::min(v[j], hi), hi, [&](double u) { return can_brake(in, geo[i], u, v[j]); });
      if (enter < v[i]) {
        change = std::max(change, v[i] - enter);
        v[i] = enter;
      }
    }
    if (change <= kSweepTolMps) break;
  }

  // Controls that drive exactly this profile.
  out.p_f_w.assign(n, 0.0);
  out.w_w.assign(n, 0.0);
  out.p_k_plus_w.assign(n, 0.0);
  out.p_k_minus_w.assign(n, 0.0);
  out.brakes_w.assign(n, 0.0);
  const double eta = physics::eta_e(car, in.r_wg);
  const double p_e_max = eta * in.fuel_power_max_w - car.p_e0_w;
  // Braking with the fuel off: u = P_k <= 0 and B = c_s u - r with r = P_p + c_s P_e0 < 0.
  // The rear brake P_brk,r = (u + k_tot B) / (1 + k_tot) >= 0 allows u >= k' r.
  const double k_harvest = in.bb.k_tot / (1.0 + in.bb.k_tot * car.c_s);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    const double f = propulsive_force_n(car, geo[i], v[i], v[j], in.mass_kg);
    const double dt = interval_time_s(v[i], v[j], geo[i].ds_m);
    out.lap_time_s += dt;
    const double p_p = f * 0.5 * (v[i] + v[j]);
    const double r = p_p + car.c_s * car.p_e0_w;
    if (r >= 0.0) {
      // Driving or coasting, no brakes: u = r / c_s. Engine first (closer to a realistic fuel
      // and battery use), the MGU-K for what the engine cannot give.
      const double p_u = p_p / car.c_s;
      const double p_e = std::min(p_u, p_e_max);
      out.p_k_plus_w[i] = std::min(in.deploy_max_w, p_u - p_e);
      out.p_f_w[i] = std::min(in.fuel_power_max_w, (p_e + car.p_e0_w) / eta);
      out.w_w[i] = in.r_wg * out.p_f_w[i];
    } else {
      const double u = in.brake_balance ? std::max(k_harvest * r, -in.harvest_max_w)
                                        : std::max(r / car.c_s, -in.harvest_max_w);
      out.p_k_minus_w[i] = u;
      out.brakes_w[i] = std::max(0.0, car.c_s * u - r);
    }
    out.fuel_j += out.p_f_w[i] * dt;
  }
  return out;
}

}  // namespace pitwall::engine::lap
