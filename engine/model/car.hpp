#pragma once
// The car and its power unit: every parameter of the paper's single-lap model (Duhr et al.
// 2023, eqs. 14-55), in SI units. Values, sources and estimates are documented in
// docs/model.md; the shipped car files live in data/cars/.
#include <string>

namespace pitwall::engine {

// One half-axis of the performance envelope, eqs. (48)-(50):
//   F_max(v, m) = quadratic * v^2 + linear * v + constant * m / m_nom.
// The v^2 and v terms are aerodynamic (downforce), the constant term is the car's weight.
struct EnvelopeAxis {
  double quadratic_n_s2_per_m2 = 0.0;  // c1 / d1
  double linear_n_s_per_m = 0.0;       // c2 / d2
  double constant_n = 0.0;             // c3 / d3, at m = m_nom
};

struct Car {
  std::string name;

  // Masses.
  double mass_car_kg = 0.0;      // car incl. driver, no fuel (eq. 13, m_car)
  double mass_nominal_kg = 0.0;  // m_nom, the mass the envelope was identified at (eq. 48)
  double fuel_tank_capacity_kg = 0.0;

  // Resistances, eqs. (16)-(19), and wheel slip (22).
  double cd0_kg_per_m = 0.0;  // aero drag coefficient, F = cd0 v^2 (N s^2/m^2)
  double cd1_kg = 0.0;        // cornering drag, F = cd1 |gamma| v^2 (gamma in 1/m)
  double c_roll = 0.0;        // rolling resistance on m g cos(theta)
  double c_s = 1.0;           // wheel-slip efficiency: wheel power = c_s (P_e + P_k)
  double gravity_mps2 = 9.81;

  // Fuel.
  double h_lhv_j_per_kg = 0.0;  // lower heating value (eq. 25)

  // Willans engine, eq. (28): P_e = eta_e(r_wg) P_f - P_e0, eta_e linear in r_wg in [0, 1]
  // (0 = waste-gate closed, 1 = fully open).
  double eta_e_wg_closed = 0.0;
  double eta_e_wg_open = 0.0;
  double p_e0_w = 0.0;

  // MGU-H, eq. (29): P_h = eta_h(r_wg) P_f <= 0 (generating). Absent on 2026-rules cars.
  bool has_mgu_h = true;
  double eta_h_wg_closed = 0.0;
  double eta_h_wg_open = 0.0;

  // Electrical losses, eqs. (30)-(33): P_dc = alpha P^2 + P.
  double alpha_k_per_w = 0.0;
  double alpha_h_per_w = 0.0;
  double alpha_b_per_w = 0.0;
  double p_aux_w = 0.0;

  // MGU-K hardware limit (mechanical, +/-); the regulation limit may be lower.
  double mgu_k_power_max_w = 0.0;

  // Performance envelope, eqs. (46)-(50).
  EnvelopeAxis lateral;   // F_lat,max: c1, c2, c3
  EnvelopeAxis traction;  // F_p,max+: d1+, d2+, d3+
  EnvelopeAxis braking;   // F_p,max-: d1-, d2-, d3- (magnitude)

  // Brake-by-wire, eqs. (51)-(55).
  double k_bb_tot = 1.0;   // rear (friction + PU) to front braking power ratio (51)
  double k_bb_fric = 1.0;  // least front-to-rear friction-brake power ratio (55)
};

}  // namespace pitwall::engine
