#include "engine/lap/lap_postprocess.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "engine/model/physics.hpp"

namespace pitwall::engine::lap {
namespace {

std::string mj(double j) {
  return fmt::format("{:.4g} MJ", j / 1e6);
}

// The most violated row of Ipopt's final point, described for a person.
std::string describe_violation(const LapProblem& p, const ProblemData& d, const LapNlp& nlp,
                               const NlpResult& result, const LapSolution& sol) {
  const NlpLayout& l = nlp.layout();
  const auto& g = result.g;
  const auto& lo = nlp.setup().g_l;
  const auto& hi = nlp.setup().g_u;
  int worst = -1;
  double worst_v = 0.0;
  for (int r = 0; r < l.m; ++r) {
    const double v = std::max({lo[r] - g[r], g[r] - hi[r], 0.0});
    if (v > worst_v) {
      worst_v = v;
      worst = r;
    }
  }
  const double se = d.sc.e_j;
  if (worst < 0 || worst_v < 1e-6) return "no constraint is violated at the final point";
  int interval = -1;
  const Family family = l.family_of_row(worst, &interval);
  const bool lap_battery_row =
      family == Family::kBattery || (family == Family::kBatteryState && interval == l.nodes - 1);
  if (family == Family::kFuel) {
    const double used = g[worst] * se;
    std::string s = "fuel energy (36): the closest lap Ipopt found burns " + mj(used) +
                    " against the allocation Delta E_f = " + mj(p.fuel_j);
    s += used > p.fuel_j
             ? " - too little fuel to drive the periodic lap"
             : " - more fuel than the car can burn in a lap (the engine can run against the "
               "brakes only as far as the brake balance (51)-(55) allows)";
    return s;
  }
  if (lap_battery_row) {
    const double got = sol.energy.battery_delta_j;
    std::string s = "battery energy (39): the closest lap Ipopt found changes the store by " +
                    mj(got) + " against the allocation Delta E_b = " + mj(p.battery_delta_j);
    const std::string fuel = p.model.fuel_energy ? "the fuel allocation Delta E_f = " + mj(p.fuel_j)
                                                 : "the fuel the flow limit (27) allows";
    s += got < p.battery_delta_j
             ? " - " + fuel +
                   " and what the MGU-K and MGU-H recover cannot both drive the periodic lap and "
                   "leave that much in the store (too little fuel or too much charge)"
             : " - the lap cannot spend that much battery energy (store -> MGU-K limit " +
                   mj(p.rules.es_to_k_max_per_lap_j) + " per lap)";
    return s;
  }
  if (family == Family::kDeploy)
    return "per-lap store -> MGU-K energy limit " + mj(p.rules.es_to_k_max_per_lap_j) +
           " cannot be kept: the closest lap deploys " + mj(g[worst] * se);
  if (family == Family::kHarvest)
    return "per-lap MGU-K -> store energy limit " + mj(recharge_max_of_lap_j(p.rules, p.overtake)) +
           " cannot be kept: the closest lap harvests " + mj(g[worst] * se);
  const std::string what =
      family == Family::kCount ? "a constraint" : std::string(descriptor(family).description);
  const std::string at = interval >= 0
                             ? " at s = " + fmt::format("{:.6g}", p.track.s_m[interval]) + " m"
                             : std::string();
  std::string s = what + at + " is violated by " + fmt::format("{:.3g}", worst_v) + " (scaled)";
  if (p.variant.pit != PitVariant::kNone) s += "; the pit-lane speed limit applies";
  return s;
}

// Physical controls of interval i at Ipopt's point.
struct IntervalState {
  double v0, v1, pf, w, kp, km, brakes;
};
IntervalState interval_state(const LapNlp& nlp, const NlpResult& result, const Scales& sc, int i) {
  const NlpLayout& l = nlp.layout();
  const auto& x = result.x;
  const int j = (i + 1) % l.nodes;
  auto at = [&](int node, int slot) { return x[l.var(node, slot)]; };
  IntervalState s{};
  s.v0 = std::sqrt(at(i, kSlotY) * sc.v2);
  s.v1 = std::sqrt(at(j, kSlotY) * sc.v2);
  const double to_w = 0.5 * (s.v0 + s.v1) * sc.f_n;  // energy per metre -> power
  s.w = at(i, kSlotFw) * to_w;
  s.pf = at(i, kSlotFa) * to_w + s.w;
  s.kp = at(i, kSlotFkp) * to_w;
  s.km = at(i, kSlotFkm) * to_w;
  s.brakes = at(i, kSlotFb) * to_w;
  return s;
}

}  // namespace

BrakeCheck check_brake_balance(const LapProblem& p, const Car& car, const ProblemData& d,
                               const LapNlp& nlp, const NlpResult& result) {
  BrakeCheck out;
  const int n = nlp.layout().nodes;
  std::vector<double> v(n);
  for (int i = 0; i < n; ++i) {
    const IntervalState s = interval_state(nlp, result, d.sc, i);
    v[i] = s.v0;
    const double u = pu_rear_power_w(car, s.pf, s.w, s.kp, s.km);
    const double front = front_brake_power_w(d.bb, u, s.brakes);
    const double rear = rear_brake_power_w(d.bb, u, s.brakes);
    const double r = std::min(s.brakes, d.bb.k_fric * rear - front);
    out.residual_w = std::max(out.residual_w, r);
    if (r > 0.0) out.residual_j += r * 2.0 * d.geometry[i].ds_m / (s.v0 + s.v1);
  }
  out.regime = regime_of_profile(car, d, v, p);
  return out;
}

bool brake_balance_binds(const Car& car, const ProblemData& d,
                         const std::vector<signed char>& regime, const LapNlp& nlp,
                         const NlpResult& result) {
  constexpr double kActiveW = 1.0;
  for (int i = 0; i < nlp.layout().nodes; ++i) {
    if (regime[i] != kRegimeBraking) continue;
    const IntervalState s = interval_state(nlp, result, d.sc, i);
    if (s.brakes < kActiveW) continue;
    const double u = pu_rear_power_w(car, s.pf, s.w, s.kp, s.km);
    const double margin = front_brake_power_w(d.bb, u, s.brakes) -
                          d.bb.k_fric * rear_brake_power_w(d.bb, u, s.brakes);
    if (margin < kActiveW) return true;
  }
  return false;
}

std::vector<signed char> without_idle_braking(const ProblemData& d,
                                              const std::vector<signed char>& regime,
                                              const LapNlp& nlp, const NlpResult& result,
                                              double idle_w) {
  std::vector<signed char> out = regime;
  bool changed = false;
  for (int i = 0; i < nlp.layout().nodes && i < static_cast<int>(regime.size()); ++i) {
    if (regime[i] != kRegimeBraking) continue;
    if (interval_state(nlp, result, d.sc, i).brakes > idle_w) continue;
    out[i] = kRegimeNotBraking;
    changed = true;
  }
  return changed ? out : std::vector<signed char>{};
}

void postprocess(const LapProblem& p, const Car& car, const ProblemData& d, const LapNlp& nlp,
                 const NlpResult& result, LapSolution& sol) {
  const NlpLayout& l = nlp.layout();
  const Scales& sc = d.sc;
  const auto& x = result.x;
  const int n = l.nodes;
  const BrakeBalance& bb = d.bb;

  LapTrajectory& tr = sol.trajectory;
  for (auto* v : {&tr.s_m, &tr.t_s, &tr.v_mps, &tr.p_f_w, &tr.p_e_w, &tr.p_k_w, &tr.p_h_w,
                  &tr.p_b_w, &tr.e_f_j, &tr.e_b_j, &tr.p_brake_front_w, &tr.p_brake_rear_w,
                  &tr.r_wg, &tr.brake_balance_slack_w, &tr.grip_traction, &tr.grip_braking})
    v->assign(n, 0.0);
  LapEnergy& en = sol.energy;
  en = LapEnergy{};
  sol.lap_energy.assign(p.laps > 1 ? static_cast<std::size_t>(p.laps) : 0, LapEnergy{});
  LapDiagnostics& dg = sol.diagnostics;
  double t = 0.0, e_f = 0.0, e_b = p.battery_init_j;
  double comp = 0.0, split = 0.0, interval_grip_max = 0.0;
  for (int i = 0; i < n; ++i) {
    const IntervalGeometry& g = d.geometry[i];
    const IntervalState st = interval_state(nlp, result, sc, i);
    const double v0 = st.v0, v1 = st.v1, pf = st.pf, w = st.w, kp = st.kp, km = st.km;
    const double brakes = st.brakes;
    const double dt = interval_time_s(v0, v1, g.ds_m);

    const double p_e = physics::engine_power_from_flows_w(car, pf, w);
    const double p_h = physics::mgu_h_power_from_flows_w(car, pf, w);
    const double p_kdc_plus = physics::with_quadratic_loss(car.alpha_k_per_w, kp);
    const double p_kdc_minus = physics::with_quadratic_loss(car.alpha_k_per_w, km);
    const double p_hdc = physics::with_quadratic_loss(car.alpha_h_per_w, p_h);
    const double p_b = p_kdc_plus + p_kdc_minus + p_hdc + car.p_aux_w;
    const double p_i = physics::battery_internal_power_w(car, p_b);

    tr.s_m[i] = p.track.s_m[i];
    tr.t_s[i] = t;
    tr.v_mps[i] = v0;
    tr.e_f_j[i] = e_f;
    tr.e_b_j[i] = e_b;
    tr.p_f_w[i] = pf;
    tr.p_e_w[i] = p_e;
    tr.p_k_w[i] = kp + km;
    tr.p_h_w[i] = p_h;
    tr.p_b_w[i] = p_b;
    // The axle split (lap_model.hpp): while braking (B above the relaxation scale, or (55)
    // holding), eps = 0 and (51)-(52) split B; otherwise the car is not braking in the sense of
    // (54) and the few watts of B are split at the limit of (55), leaving eps = u + ... > 0.
    const double u = pu_rear_power_w(car, pf, w, kp, km);
    double front = front_brake_power_w(bb, u, brakes), rear = rear_brake_power_w(bb, u, brakes);
    if (!p.model.brake_balance) {
      front = brakes;
      rear = 0.0;
    } else if (front < bb.k_fric * rear) {
      rear = brakes / (1.0 + bb.k_fric);
      front = brakes - rear;
    }
    tr.p_brake_front_w[i] = front;
    tr.p_brake_rear_w[i] = rear;
    tr.r_wg[i] = pf > 1.0 ? std::clamp(w / pf, 0.0, 1.0) : 0.0;
    const double eps = u - rear + bb.k_tot * front;  // (52)
    tr.brake_balance_slack_w[i] = eps;

    // Grip usage at node i: the mean of its two intervals' forces at its speed (lap_pieces.hpp),
    // reported on the half-ellipse of that force's sign; the interval's own check at its mean
    // speed enters the maximum.
    const IntervalGeometry& gp = d.geometry[(i + n - 1) % n];
    const double vm = interval_state(nlp, result, sc, (i + n - 1) % n).v0;
    const double m = p.mass_of_interval_kg(i);
    const double f_p = propulsive_force_n(car, g, v0, v1, m);
    const double f_node = 0.5 * (propulsive_force_n(car, gp, vm, v0, m) + f_p);
    const double node_usage =
        grip_usage(car, f_node, v0, g.curvature0_per_m, m, g.downforce0_factor);
    const double lateral = lateral_usage(car, v0, g.curvature0_per_m, m, g.downforce0_factor);
    tr.grip_traction[i] = f_node >= 0.0 ? node_usage : lateral;
    tr.grip_braking[i] = f_node < 0.0 ? node_usage : lateral;
    interval_grip_max = std::max(
        interval_grip_max,
        grip_usage(car, f_p, 0.5 * (v0 + v1), g.mean_curvature_per_m(), m, g.downforce_factor));

    for (LapEnergy* e : {&en, p.laps > 1 ? &sol.lap_energy[i / (n / p.laps)] : nullptr}) {
      if (e == nullptr) continue;
      e->fuel_j += pf * dt;
      e->es_to_k_j += p_kdc_plus * dt;
      e->k_to_es_j -= p_kdc_minus * dt;
      e->mgu_h_j -= p_hdc * dt;
      e->aux_j += car.p_aux_w * dt;
      e->battery_delta_j -= p_i * dt;
    }
    if (p.model.brake_balance) {
      comp = std::max(comp, std::min(brakes, eps));  // (54)
      comp =
          std::max(comp, std::min(brakes, bb.k_fric * (u + bb.k_tot * brakes) / (1.0 + bb.k_tot) -
                                              (brakes - u) / (1.0 + bb.k_tot)));  // (55)
    }
    split = std::max(split, std::min(kp, -km));
    t += dt;
    e_f += pf * dt;
    e_b -= p_i * dt;
  }
  sol.lap_time_s = t;
  dg.complementarity_max_w = comp;
  dg.mgu_k_split_max_w = split;
  dg.penalty_s = nlp.penalty(x.data());
  // Without (36) there is no allocation to meet: NaN, so that no reader takes 0 for a met one.
  dg.fuel_residual_j =
      p.model.fuel_energy ? en.fuel_j - p.fuel_j : std::numeric_limits<double>::quiet_NaN();
  dg.battery_residual_j = p.model.battery_energy ? en.battery_delta_j - p.battery_delta_j : 0.0;
  dg.max_grip_usage = interval_grip_max;
  for (int i = 0; i < n; ++i)
    dg.max_grip_usage = std::max({dg.max_grip_usage, tr.grip_traction[i], tr.grip_braking[i]});
  {
    const auto& g = result.g;
    const auto& lo = nlp.setup().g_l;
    const auto& hi = nlp.setup().g_u;
    double worst = 0.0;
    for (int r = 0; r < l.m; ++r) worst = std::max({worst, lo[r] - g[r], g[r] - hi[r]});
    dg.max_constraint_violation = worst;
  }

  const auto& lambda = result.lambda;
  if (sol.converged()) {
    LapSensitivities& s = sol.sensitivities;
    s.valid = true;
    s.fuel_priced = l.has(Family::kFuel);
    if (s.fuel_priced) s.dt_dfuel_s_per_j = -lambda[l.row(Family::kFuel)] / sc.e_j;
    if (l.has(Family::kBattery)) {
      s.dt_dbattery_s_per_j = lambda[l.row(Family::kBattery)] / sc.e_j;
    } else if (l.has(Family::kBatteryState) && p.model.battery_energy) {
      // The last state row holds E_b(S) = E_b,init + Delta E_b (lap_families.cpp).
      s.dt_dbattery_s_per_j = lambda[l.row(Family::kBatteryState, n - 1)] / sc.e_j;
    }
    s.dt_dmass_s_per_kg = nlp.mass_derivative(x.data(), lambda.data(), 1.0);
    if (!p.interval_mass_kg.empty())
      s.dt_dinterval_mass_s_per_kg = nlp.interval_mass_derivatives(x.data(), lambda.data(), 1.0);
  }

  sol.warm_start.x = x;
  sol.warm_start.z_l = result.z_l;
  sol.warm_start.z_u = result.z_u;
  sol.warm_start.lambda = lambda;
  sol.warm_start.nodes = static_cast<std::size_t>(n);
  sol.warm_start.layout_key = l.key();

  switch (sol.status) {
    case LapStatus::kOptimal:
      sol.reason = "optimal: lap time " + fmt::format("{:.7g}", t) + " s";
      break;
    case LapStatus::kAcceptable:
      sol.reason = "converged to Ipopt's acceptable tolerance only: lap time " +
                   fmt::format("{:.7g}", t) + " s";
      break;
    case LapStatus::kInfeasible:
      sol.reason = "infeasible: " + describe_violation(p, d, nlp, result, sol);
      break;
    case LapStatus::kIterationLimit:
      sol.reason = "iteration limit reached after " + std::to_string(dg.iterations) +
                   " iterations; at the last point: " + describe_violation(p, d, nlp, result, sol);
      break;
    case LapStatus::kTimeLimit:
      sol.reason = "time limit reached after " + std::to_string(dg.iterations) +
                   " iterations; at the last point: " + describe_violation(p, d, nlp, result, sol);
      break;
    default:
      sol.reason = "numerical failure (Ipopt return code " + std::to_string(dg.ipopt_return_code) +
                   "); at the last point: " + describe_violation(p, d, nlp, result, sol);
      break;
  }
}

}  // namespace pitwall::engine::lap
