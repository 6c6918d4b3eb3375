#include "engine/qss/qss.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/model/active_aero.hpp"
#include "engine/model/error.hpp"
#include "engine/model/physics.hpp"
#include "engine/qss/apexes.hpp"
#include "engine/qss/point_mass.hpp"
#include "engine/qss/power_split.hpp"
#include "engine/qss/speed_profile.hpp"

namespace pitwall::engine {
namespace {

void check_inputs(const Track& track, const Regulations& rules, const Car& car,
                  const QssOptions& options) {
  std::vector<FieldProblem> problems;
  const std::string t = "track '" + track.name + "'";
  const std::size_t n = track.size();
  if (n < 3) problems.push_back({t + ": s_m", "has " + std::to_string(n) + " samples", ">= 3"});
  if (track.curvature_per_m.size() != n) {
    problems.push_back({t + ": curvature_per_m",
                        "has " + std::to_string(track.curvature_per_m.size()) + " values for " +
                            std::to_string(n) + " samples",
                        "one per sample"});
  }
  if (!track.slope_rad.empty() && track.slope_rad.size() != n) {
    problems.push_back({t + ": slope_rad",
                        "has " + std::to_string(track.slope_rad.size()) + " values for " +
                            std::to_string(n) + " samples",
                        "one per sample, or none for a flat track"});
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double next = i + 1 < n ? track.s_m[i + 1] : track.length_m;
    if (!(std::isfinite(track.s_m[i]) && next > track.s_m[i] && std::isfinite(next))) {
      problems.push_back({t + ": s_m[" + std::to_string(i) + "]",
                          "samples must increase and end before length_m",
                          "s_m[i] < s_m[i+1] < length_m"});
      break;
    }
  }
  for (std::size_t i = 0; i < track.curvature_per_m.size(); ++i) {
    if (!std::isfinite(track.curvature_per_m[i])) {
      problems.push_back({t + ": curvature_per_m[" + std::to_string(i) + "]", "is not finite", ""});
      break;
    }
  }
  for (std::size_t i = 0; i < track.slope_rad.size(); ++i) {
    if (!(std::abs(track.slope_rad[i]) < 0.5)) {
      problems.push_back({t + ": slope_rad[" + std::to_string(i) + "]", "is not a road slope",
                          "|theta| < 0.5 rad"});
      break;
    }
  }
  if (!(options.mass_kg > 0.0 && std::isfinite(options.mass_kg))) {
    problems.push_back({"mass_kg", "must be a positive finite mass", "> 0"});
  }
  if (!options.speed_cap_mps.empty()) {
    if (options.speed_cap_mps.size() != n) {
      problems.push_back({"speed_cap_mps",
                          "has " + std::to_string(options.speed_cap_mps.size()) + " values for " +
                              std::to_string(n) + " samples",
                          "one per sample, or none"});
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        if (!(options.speed_cap_mps[i] > 0.0)) {
          problems.push_back(
              {"speed_cap_mps[" + std::to_string(i) + "]", "must be positive", "> 0"});
          break;
        }
      }
    }
  }
  if (!std::isfinite(fuel_power_max_w(rules, car.h_lhv_j_per_kg))) {
    problems.push_back({"regulations '" + rules.name + "'",
                        "set no fuel mass-flow or energy-flow limit, so engine power is unbounded",
                        "at least one fuel limit"});
  }
  if (!problems.empty()) throw InputError(std::move(problems));
}

// Energy of step-mean powers: sum of x_i dt_i over the closed lap.
double integrate(const std::vector<double>& x, const std::vector<double>& dt) {
  double sum = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) sum += x[i] * dt[i];
  return sum;
}

}  // namespace

QssResult simulate_qss(const Track& track, const Car& car_in, const Regulations& rules,
                       const QssOptions& options) {
  check_inputs(track, rules, car_in, options);
  const Car car = qss::effective_car(car_in, rules);
  const qss::PointMass model(car, rules, options.mass_kg);
  const std::size_t n = track.size();

  // Active aero: the car's Straight-Mode factors on the scheduled steps, as the lap NLP has them.
  const std::vector<bool> straight = straight_mode_intervals(track, car, rules);
  std::vector<qss::StepGeometry> steps(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double next = i + 1 < n ? track.s_m[i + 1] : track.length_m;
    steps[i] = {next - track.s_m[i], track.curvature_per_m[i],
                track.slope_rad.empty() ? 0.0 : track.slope_rad[i]};
    if (straight[i]) {
      steps[i].drag_factor = car.straight_mode.drag_factor;
      steps[i].downforce_factor = car.straight_mode.downforce_factor;
    }
  }

  // Speed limit per sample: the lateral half-axis (42) = (48) at the sample's aero and the
  // caller's cap; where neither limits the speed, a global bound so that the sweeps start from
  // finite speeds.
  std::vector<double> cap(n);
  for (std::size_t i = 0; i < n; ++i) {
    cap[i] = physics::lateral_speed_limit_mps(car, track.curvature_per_m[i], options.mass_kg,
                                              steps[i].downforce_factor);
    if (!options.speed_cap_mps.empty()) cap[i] = std::min(cap[i], options.speed_cap_mps[i]);
  }
  if (std::any_of(cap.begin(), cap.end(), [](double c) { return !std::isfinite(c); })) {
    const double bound = qss::speed_bound_mps(model, steps);
    for (auto& c : cap) c = std::min(c, bound);
  }
  auto profile = qss::periodic_speed_profile(model, steps, cap);

  QssResult r;
  r.v_mps = std::move(profile.v_mps);
  r.iterations = profile.sweeps;
  r.r_wg = model.r_wg();
  r.fuel_power_max_w = model.fuel_power_max_w();
  r.engine_power_max_w = model.engine_power_max_w();
  r.mgu_k_harvest_max_w = physics::mgu_k_harvest_limit_w(car, rules);
  if (car_in.has_mgu_h && !rules.mgu_h_allowed) {
    r.notes.push_back("MGU-H switched off: regulations '" + rules.name + "' do not allow one");
  }
  const auto& v = r.v_mps;

  r.t_s.assign(n, 0.0);
  std::vector<double> dt(n);
  for (std::size_t i = 0; i < n; ++i) {
    dt[i] = 2.0 * steps[i].ds_m / (v[i] + v[(i + 1) % n]);
    if (i + 1 < n) r.t_s[i + 1] = r.t_s[i] + dt[i];
  }
  r.lap_time_s = r.t_s[n - 1] + dt[n - 1];
  r.top_speed_mps = *std::max_element(v.begin(), v.end());

  // Each step's mean propulsive power from its work-energy balance (15): the wheel work is
  // the kinetic energy gained plus the work against drag (at the step's mean v^2, exact for a
  // constant net force). Using step means makes the energy accounting close over the lap:
  // the propulsive work equals the drag work, as the kinetic energy returns to its start.
  r.p_f_w.resize(n);
  r.p_k_w.resize(n);
  r.p_h_w.resize(n);
  r.p_brake_w.resize(n);
  r.p_brake_front_w.resize(n);
  r.p_brake_rear_w.resize(n);
  std::vector<double> deploy_dc(n), harvest_dc(n), h_dc(n), p_internal(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    const auto& g = steps[i];
    const double v_rms = std::sqrt(0.5 * (v[i] * v[i] + v[j] * v[j]));
    const double work_j =
        0.5 * options.mass_kg * (v[j] * v[j] - v[i] * v[i]) +
        model.drag_force_n(v_rms, g.curvature_per_m, g.slope_rad, g.drag_factor) * g.ds_m;
    const auto split = qss::split_power(model, work_j / dt[i], g.ds_m / dt[i]);
    r.p_f_w[i] = split.p_f_w;
    r.p_k_w[i] = split.p_k_w;
    r.p_h_w[i] = split.p_h_w;
    r.p_brake_front_w[i] = split.p_brake_front_w;
    r.p_brake_rear_w[i] = split.p_brake_rear_w;
    r.p_brake_w[i] = split.p_brake_front_w + split.p_brake_rear_w;
    // Electrical side, (30)-(33).
    const double k_dc = physics::with_quadratic_loss(car.alpha_k_per_w, split.p_k_w);
    deploy_dc[i] = std::max(k_dc, 0.0);
    harvest_dc[i] = std::max(-k_dc, 0.0);
    h_dc[i] = -physics::with_quadratic_loss(car.alpha_h_per_w, split.p_h_w);
    p_internal[i] = physics::battery_internal_power_w(
        car, physics::battery_terminal_power_w(car, split.p_k_w, split.p_h_w));
  }
  r.fuel_j = integrate(r.p_f_w, dt);
  r.es_to_k_j = integrate(deploy_dc, dt);
  r.k_to_es_j = integrate(harvest_dc, dt);
  r.mgu_h_j = integrate(h_dc, dt);
  r.battery_delta_j = -integrate(p_internal, dt);

  for (const std::size_t i : qss::find_apexes(v, options.apex_prominence_mps)) {
    r.apexes.push_back({track.s_m[i], v[i]});
  }
  return r;
}

}  // namespace pitwall::engine
