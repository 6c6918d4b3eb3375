#include "engine/lap/lap_setup.hpp"
#include "engine/model/active_aero.hpp"

#include <algorithm>
#include <cmath>

#include "engine/model/physics.hpp"

namespace pitwall::engine::lap {
namespace {

constexpr double kInf = 1e20;  // Ipopt treats |bound| >= 1e19 as no bound
constexpr double kMinSpeedMps = 1.0;
constexpr double kMaxSpeedMps = 150.0;

}  // namespace

PowerLimits power_limits(const Car& car, const Regulations& rules) {
  PowerLimits l;
  l.fuel_power_max_w = fuel_power_max_w(rules, car.h_lhv_j_per_kg);
  l.deploy_max_w = physics::mgu_k_deploy_limit_w(car, rules, 0.0);
  l.harvest_max_w = physics::mgu_k_harvest_limit_w(car, rules);
  // C5.12.4 is measured where the MGU-K limit is: at DC the shaft harvest h puts h - alpha h^2
  // into the store (31).
  l.harvest_measured_at_dc = rules.mgu_k_limit_point == PowerMeasurePoint::kDc;
  l.full_throttle_harvest_w = rules.mgu_k_full_throttle_harvest_max_w;
  const double h = l.harvest_max_w;
  l.harvest_max_measured_w = l.harvest_measured_at_dc ? h - car.alpha_k_per_w * h * h : h;
  return l;
}

std::vector<bool> straight_mode_schedule(const LapProblem& p, const Car& car) {
  return straight_mode_intervals(p.track, car, p.rules);
}

ProblemData build_problem_data(const LapProblem& p, const Car& car, const PowerLimits& limits) {
  ProblemData d;
  const Track& t = p.track;
  const int n = static_cast<int>(t.size());
  d.geometry.resize(n);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    IntervalGeometry& g = d.geometry[i];
    g.ds_m = t.step_m;
    g.curvature0_per_m = t.curvature_per_m[i];
    g.curvature1_per_m = t.curvature_per_m[j];
    g.drag_curvature_per_m =
        0.5 * (std::abs(t.curvature_per_m[i]) + std::abs(t.curvature_per_m[j]));
    g.slope_rad = 0.5 * (t.slope_rad[i] + t.slope_rad[j]);
  }
  // Active aero: the car's Straight-Mode factors on the scheduled intervals; Corner Mode (1, 1)
  // elsewhere and without a schedule, which leaves every aero term the car's own.
  const std::vector<bool> straight = straight_mode_schedule(p, car);
  for (int i = 0; i < n; ++i) {
    if (!straight[i]) continue;
    d.geometry[i].drag_factor = car.straight_mode.drag_factor;
    d.geometry[i].downforce_factor = car.straight_mode.downforce_factor;
  }
  for (int i = 0; i < n; ++i) {
    const IntervalGeometry& prev = d.geometry[(i + n - 1) % n];
    const IntervalGeometry& next = d.geometry[(i + 1) % n];
    IntervalGeometry& g = d.geometry[i];
    g.prev_drag_curvature_per_m = prev.drag_curvature_per_m;
    g.prev_slope_rad = prev.slope_rad;
    g.prev_drag_factor = prev.drag_factor;
    g.downforce0_factor = std::min(prev.downforce_factor, g.downforce_factor);
    g.downforce1_factor = std::min(g.downforce_factor, next.downforce_factor);
  }
  d.v_cap_mps.assign(n, kMaxSpeedMps);
  const double v_pit = p.rules.pit_lane_speed_limit_mps;
  if (!p.lap_pit.empty()) {
    // A run of laps: each lap's variant on its own stretch, in the lap's coordinates; an
    // in-lap's end is the next lap's start node, which its out-lap caps.
    const int per_lap = n / p.laps;
    const double lap_m = t.length_m / p.laps;
    for (int j = 0; j < n; ++j) {
      const int lap = j / per_lap;
      const double s = t.s_m[j] - lap * lap_m;
      const PitVariant v = p.lap_pit[static_cast<std::size_t>(lap)];
      if ((v == PitVariant::kInLap && s >= t.pit_entry_m) ||
          (v == PitVariant::kOutLap && s <= t.pit_exit_m))
        d.v_cap_mps[j] = v_pit;
    }
  } else if (p.variant.pit == PitVariant::kInLap) {
    // (70): v <= v_pit on [s_pit_entry, S]; s = S is node 0 (periodic lap).
    for (int j = 0; j < n; ++j)
      if (t.s_m[j] >= t.pit_entry_m) d.v_cap_mps[j] = v_pit;
    d.v_cap_mps[0] = v_pit;
  } else if (p.variant.pit == PitVariant::kOutLap) {
    // (71): v <= v_pit on [0, s_pit_exit].
    for (int j = 0; j < n; ++j)
      if (t.s_m[j] <= t.pit_exit_m) d.v_cap_mps[j] = v_pit;
  }
  d.bb.k_tot = car.k_bb_tot;
  d.bb.k_fric = car.k_bb_fric;
  d.r_wg_guess = physics::wastegate_for_max_power(car);

  GuessInputs in;
  in.car = &car;
  in.bb = d.bb;
  in.brake_balance = p.model.brake_balance;
  in.geometry = &d.geometry;
  in.v_cap_mps = d.v_cap_mps;
  in.mass_kg = p.mass_kg;
  in.fuel_power_max_w = limits.fuel_power_max_w;
  in.deploy_max_w = limits.deploy_max_w;
  in.harvest_max_w = limits.harvest_max_w;
  in.r_wg = d.r_wg_guess;
  d.guess = make_initial_guess(in);
  return d;
}

std::vector<signed char> regime_of_profile(const Car& car, const ProblemData& d,
                                           const std::vector<double>& v, const LapProblem& p) {
  constexpr double kCoastingW = 100.0;  // |r| below this counts as coasting, not braking
  const int n = static_cast<int>(v.size());
  std::vector<signed char> regime(n, kRegimeNotBraking);
  for (int i = 0; i < n; ++i) {
    const double v0 = v[i], v1 = v[(i + 1) % n];
    const double p_p =
        propulsive_force_n(car, d.geometry[i], v0, v1, p.mass_of_interval_kg(i)) * 0.5 * (v0 + v1);
    if (p_p + car.c_s * car.p_e0_w < -kCoastingW) regime[i] = kRegimeBraking;
  }
  return regime;
}

FamilyContext family_context(const LapProblem& p, const PowerLimits& limits,
                             const std::vector<signed char>& regime, const Scales& sc) {
  return {.problem = &p,
          .limits = &limits,
          .regime = &regime,
          .energy_unit_j = sc.e_j,
          .nodes = static_cast<int>(p.track.size()),
          .laps = p.laps};
}

LayoutRows layout_rows(const LapProblem& p, const PowerLimits& limits,
                       const std::vector<signed char>& regime) {
  return present_families(family_context(p, limits, regime, Scales{}));
}

NlpSetup build_setup(const LapProblem& p, const Car& car, const PowerLimits& limits,
                     const ProblemData& d, const LapOptions& options,
                     const std::vector<signed char>& regime) {
  const Regulations& r = p.rules;
  const int n = static_cast<int>(d.geometry.size());
  NlpSetup s;
  s.layout = make_layout(n, present_families(family_context(p, limits, regime, d.sc)));
  const NlpLayout& l = s.layout;
  s.car = car;
  s.ctx.bb = d.bb;
  s.ctx.sc = d.sc;
  s.ctx.mgu_k_split_weight = options.relaxation.mgu_k_split_weight_s;
  s.ctx.control_regularization = options.relaxation.control_regularization_s;
  s.ctx.fuel_power_max_w = limits.fuel_power_max_w;
  s.ctx.deploy_max_w = limits.deploy_max_w;
  s.ctx.harvest_max_w = limits.harvest_max_w;
  if (l.has(Family::kDeployTaper))
    s.ctx.deploy_taper = physics::smooth_deploy_taper(deploy_taper_of_lap(r, p.overtake),
                                                      r.mgu_k_limit_point == PowerMeasurePoint::kDc,
                                                      kDeployTaperSmoothingMps);
  s.ctx.full_throttle_harvest_w = limits.full_throttle_harvest_w;
  s.ctx.harvest_max_measured_w = limits.harvest_max_measured_w;
  s.ctx.harvest_measured_at_dc = limits.harvest_measured_at_dc;
  s.geometry = d.geometry;
  s.mass_kg = p.mass_kg;
  s.interval_mass_kg = p.interval_mass_kg;
  s.fuel_price_s_per_mj = p.fuel_price_s_per_j;
  for (double& price : s.fuel_price_s_per_mj) price *= d.sc.e_j;

  const Scales& sc = d.sc;
  s.x_l.assign(l.n, 0.0);
  s.x_u.assign(l.n, 0.0);
  s.x0.assign(l.n, 0.0);
  const Guess& g = d.guess;
  for (int i = 0; i < n; ++i) {
    auto set = [&](int slot, double lo, double hi, double x0) {
      const int k = l.var(i, slot);
      s.x_l[k] = lo;
      s.x_u[k] = hi;
      s.x0[k] = std::clamp(x0, lo, hi);
    };
    // Guess controls as energies per metre over the guess's mean speed.
    const double v_mean = 0.5 * (g.v_mps[i] + g.v_mps[(i + 1) % n]);
    const double to_f = 1.0 / (v_mean * sc.f_n);
    set(kSlotY, kMinSpeedMps * kMinSpeedMps / sc.v2, d.v_cap_mps[i] * d.v_cap_mps[i] / sc.v2,
        g.v_mps[i] * g.v_mps[i] / sc.v2);
    set(kSlotFa, 0.0, kInf, (g.p_f_w[i] - g.w_w[i]) * to_f);
    set(kSlotFw, 0.0, kInf, g.w_w[i] * to_f);
    set(kSlotFkp, 0.0, limits.deploy_max_w > 0.0 ? kInf : 0.0, g.p_k_plus_w[i] * to_f);
    set(kSlotFkm, limits.harvest_max_w > 0.0 ? -kInf : 0.0, 0.0, g.p_k_minus_w[i] * to_f);
    const signed char mode = regime.empty() ? static_cast<signed char>(kRegimeFree) : regime[i];
    set(kSlotFb, 0.0, mode == kRegimeNotBraking ? 0.0 : kInf, g.brakes_w[i] * to_f);
    if (l.battery_states) {
      const double e0 = p.battery_init_j / sc.e_j;
      const double ramp = (p.battery_init_j + p.battery_delta_j * i / n) / sc.e_j;
      if (i == 0)
        set(kSlotEb, e0, e0, e0);  // (38), fixed
      else
        set(kSlotEb, 0.0, r.battery_window_j / sc.e_j, ramp);  // (40)-(41)
    }
  }

  // Row bounds, family by family (lap_families.cpp).
  s.g_l.assign(l.m, 0.0);
  s.g_u.assign(l.m, 0.0);
  fill_row_bounds(family_descriptors(), family_context(p, limits, regime, sc), l.families,
                  s.g_l.data(), s.g_u.data());
  return s;
}

}  // namespace pitwall::engine::lap
