#pragma once
// The lap NLP's model on one interval [s_i, s_{i+1}] of the discretisation, templated on the
// scalar type so that values (double), exact derivatives (Dual2) and the mass sensitivity
// (Dual2<1> in m) come from the same expressions. Built on engine/model/physics.hpp, which the
// QSS simulation uses too. docs/lap-solver.md derives the discretisation.
//
// Discretisation (per interval, controls held constant):
//   dt = 2 ds / (v0 + v1) = ds / v_mean                       time, from (14)
//   F_p = m (v1^2 - v0^2) / (2 ds) + (F_d(v0) + F_d(v1)) / 2  force from the kinetic energy
//                                                              balance of (15)
//   P_p = F_p v_mean                                          so that P_p dt = F_p ds (20)
// The power unit's powers are the interval's constants; energies are power times dt. The NLP
// uses each power divided by v_mean as its variable (an energy per metre, N): then the fuel
// energy is f_f ds, the engine and brake-balance relations stay linear, and the power limits
// read f <= P_max / v_mean (lap_pieces.hpp).
#include "engine/lap/dual.hpp"
#include "engine/model/car.hpp"
#include "engine/model/physics.hpp"

namespace pitwall::engine::lap {

// What the functions need about one interval's geometry.
struct IntervalGeometry {
  double ds_m = 0.0;
  double drag_curvature_per_m = 0.0;  // mean |gamma| of the two nodes, for (17)
  double slope_rad = 0.0;             // mean of the two nodes, for (18)-(19)
  double curvature0_per_m = 0.0;      // gamma at the interval's start node, for (42)
  double curvature1_per_m = 0.0;      // gamma at its end node
  // The interval before the start node (for the node's grip, which sees both intervals).
  double prev_drag_curvature_per_m = 0.0;
  double prev_slope_rad = 0.0;
  // Active aero (2026 B7.1; docs/model.md, "Active aero"): the interval's factors on cd0 and on
  // the envelope's v^2 terms (Corner Mode: 1 and 1, the car's own coefficients exactly), the
  // downforce factor at its start and end nodes (the smaller of the two intervals meeting there:
  // the wings move at a node, and its grip must hold in both modes) and the previous interval's
  // drag factor.
  double drag_factor = 1.0;
  double downforce_factor = 1.0;
  double downforce0_factor = 1.0;
  double downforce1_factor = 1.0;
  double prev_drag_factor = 1.0;
  IntervalGeometry previous() const {
    IntervalGeometry g{ds_m, prev_drag_curvature_per_m, prev_slope_rad, 0.0, curvature0_per_m, 0.0,
                       0.0};
    g.drag_factor = prev_drag_factor;
    return g;
  }
  double mean_curvature_per_m() const { return 0.5 * (curvature0_per_m + curvature1_per_m); }
};

// Brake-by-wire constants of (51)-(55).
struct BrakeBalance {
  double k_tot = 1.0;
  double k_fric = 1.0;
};

template <typename T>
T interval_time_s(const T& v0, const T& v1, double ds_m) {
  return (2.0 * ds_m) / (v0 + v1);
}

// Mean propulsive force over the interval from the kinetic-energy form of (15)-(19).
template <typename T, typename M>
T propulsive_force_n(const Car& car, const IntervalGeometry& g, const T& v0, const T& v1,
                     const M& mass_kg) {
  const T drag =
      0.5 *
      (physics::drag_force_n(car, v0, g.drag_curvature_per_m, g.slope_rad, mass_kg, g.drag_factor) +
       physics::drag_force_n(car, v1, g.drag_curvature_per_m, g.slope_rad, mass_kg, g.drag_factor));
  return mass_kg * ((v1 * v1 - v0 * v0) * (0.5 / g.ds_m)) + drag;
}

// (F_lat / F_lat,max)^2 of (46)-(47) at speed v, from (42) and (48); `downforce` scales the
// envelope's v^2 term (active aero, IntervalGeometry).
template <typename T, typename M>
T lateral_usage(const Car& car, const T& v, double curvature_per_m, const M& mass_kg,
                double downforce) {
  return square(physics::lateral_force_n(v, curvature_per_m, mass_kg) /
                physics::envelope_force_n(car.lateral, v, mass_kg, car.mass_nominal_kg, downforce));
}

// (43)-(47) in one function of the interval force: with the split F_p = F_p+ + F_p-, F_p+ >= 0,
// F_p- <= 0, the optimal split is F_p+ = max(F_p, 0), F_p- = min(F_p, 0) (any other split only
// uses more of both half-ellipses), so the two half-ellipse constraints are exactly
//   F_p^2 / F_p,max,sign(F_p)(v)^2 + (F_lat / F_lat,max)^2 <= 1,
// with the traction half-axis (49) for F_p >= 0 and the braking one (50) for F_p < 0. The
// function is continuously differentiable (both branches have value and slope 0 at F_p = 0);
// only its curvature jumps there. docs/lap-solver.md explains why this beats the split.
template <typename T, typename M>
T grip_usage(const Car& car, const T& f_p, const T& v, double curvature_per_m, const M& mass_kg,
             double downforce) {
  const EnvelopeAxis& axis = value_of(f_p) >= 0.0 ? car.traction : car.braking;
  return square(f_p / physics::envelope_force_n(axis, v, mass_kg, car.mass_nominal_kg, downforce)) +
         lateral_usage(car, v, curvature_per_m, mass_kg, downforce);
}

// Brake-by-wire (51)-(55) without the slack eps. Let u = (P_e + P_e0) + P_k be the power unit's
// power at the rear axle beyond the engine drag (the left-hand side of (52) without the rear
// brake) and B = P_brk,f + P_brk,r the total friction braking power. While the friction brakes
// act, (54) gives eps = 0 and (52) with (51) splits B as
//   P_brk,f = (B - u) / (1 + k_tot),   P_brk,r = (u + k_tot B) / (1 + k_tot).
// Then (23) for the rear brake is P_brk,r >= 0, (23) for the front follows from (55), and the
// complementarity (54) with (55) becomes a vanishing constraint: wherever B > 0,
// P_brk,f >= k_fric P_brk,r, i.e. B (k_fric P_brk,r - P_brk,f) <= 0. Where B = 0, eps = u >= 0
// is (53), which the power balance makes u = P_p / c_s + P_e0 >= 0 automatically only when
// braking is not needed; docs/lap-solver.md shows the equivalence.
template <typename T>
T pu_rear_power_w(const Car& car, const T& p_f, const T& w, const T& p_k_plus, const T& p_k_minus) {
  return (physics::engine_power_from_flows_w(car, p_f, w) + car.p_e0_w) + p_k_plus + p_k_minus;
}
template <typename T>
T rear_brake_power_w(const BrakeBalance& bb, const T& u, const T& brakes) {
  return (u + bb.k_tot * brakes) * (1.0 / (1.0 + bb.k_tot));
}
template <typename T>
T front_brake_power_w(const BrakeBalance& bb, const T& u, const T& brakes) {
  return (brakes - u) * (1.0 / (1.0 + bb.k_tot));
}

// Propulsive power (22) + (24) from the controls, with P_e from (28) in flow form
// (physics::engine_power_from_flows_w, w = r_wg P_f), P_k = P_k+ + P_k- and the total friction
// brake power B.
template <typename T>
T propulsive_power_w(const Car& car, const T& p_f, const T& w, const T& p_k_plus,
                     const T& p_k_minus, const T& brakes) {
  return car.c_s * (physics::engine_power_from_flows_w(car, p_f, w) + p_k_plus + p_k_minus) -
         brakes;
}

// DC power of the MGU-K (31) with the split P_k = P_k+ + P_k- (only one is non-zero at a
// solution, see the split penalty), and the battery's internal power (30), (32), (33).
template <typename T>
T mgu_k_dc_power_w(const Car& car, const T& p_k_plus, const T& p_k_minus) {
  return physics::with_quadratic_loss(car.alpha_k_per_w, p_k_plus) +
         physics::with_quadratic_loss(car.alpha_k_per_w, p_k_minus);
}
template <typename T>
T battery_internal_power_from_controls_w(const Car& car, const T& p_f, const T& w,
                                         const T& p_k_plus, const T& p_k_minus) {
  const T p_h = physics::mgu_h_power_from_flows_w(car, p_f, w);
  const T p_b = mgu_k_dc_power_w(car, p_k_plus, p_k_minus) +
                physics::with_quadratic_loss(car.alpha_h_per_w, p_h) + car.p_aux_w;
  return physics::battery_internal_power_w(car, p_b);
}

}  // namespace pitwall::engine::lap
