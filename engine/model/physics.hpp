#pragma once
// The paper's model equations, written once and templated on the scalar type so that the QSS
// simulation (double), the lap NLP (double) and derivative tests (dual numbers / finite
// differences) evaluate exactly the same expressions. Equation numbers: Duhr et al. 2023.
#include <cmath>

#include "engine/model/car.hpp"

namespace pitwall::engine::physics {

using std::abs;
using std::cos;
using std::sin;

// Eqs. (16)-(19): total resistance F_d = (cd0 + cd1 |gamma|) v^2 + m g sin(theta)
//                                         + c_roll m g cos(theta).
template <typename T>
T drag_force_n(const Car& car, const T& v, double curvature_per_m, double slope_rad,
               double mass_kg) {
  const double aero = car.cd0_kg_per_m + car.cd1_kg * std::abs(curvature_per_m);
  const double gravity = mass_kg * car.gravity_mps2 *
                         (std::sin(slope_rad) + car.c_roll * std::cos(slope_rad));
  return aero * v * v + gravity;
}

// Eqs. (48)-(50): half-axis of the envelope at speed v for a car of mass m.
template <typename T>
T envelope_force_n(const EnvelopeAxis& axis, const T& v, double mass_kg, double mass_nominal_kg) {
  return axis.quadratic_n_s2_per_m2 * v * v + axis.linear_n_s_per_m * v +
         axis.constant_n * (mass_kg / mass_nominal_kg);
}

// Eq. (42): lateral force for uniform circular motion on the racing line.
template <typename T>
T lateral_force_n(const T& v, double curvature_per_m, double mass_kg) {
  return mass_kg * v * v * curvature_per_m;
}

// Efficiencies interpolated linearly in the waste-gate position r_wg in [0, 1].
template <typename T>
T eta_e(const Car& car, const T& r_wg) {
  return car.eta_e_wg_closed + (car.eta_e_wg_open - car.eta_e_wg_closed) * r_wg;
}
template <typename T>
T eta_h(const Car& car, const T& r_wg) {
  if (!car.has_mgu_h) return T(0.0);
  return car.eta_h_wg_closed + (car.eta_h_wg_open - car.eta_h_wg_closed) * r_wg;
}

// Eq. (28), Willans engine: P_e = eta_e(r_wg) P_f - P_e0.
template <typename T>
T engine_power_w(const Car& car, const T& p_f, const T& r_wg) {
  return eta_e(car, r_wg) * p_f - car.p_e0_w;
}

// Eq. (29): MGU-H power (<= 0, generating).
template <typename T>
T mgu_h_power_w(const Car& car, const T& p_f, const T& r_wg) {
  return eta_h(car, r_wg) * p_f;
}

// Eqs. (31)-(33): quadratic loss model P_dc = alpha P^2 + P.
template <typename T>
T with_quadratic_loss(double alpha_per_w, const T& p) {
  return alpha_per_w * p * p + p;
}

// Eq. (30): battery terminal power P_b = P_k,dc + P_h,dc + P_aux.
template <typename T>
T battery_terminal_power_w(const Car& car, const T& p_k, const T& p_h) {
  return with_quadratic_loss(car.alpha_k_per_w, p_k) +
         with_quadratic_loss(car.alpha_h_per_w, p_h) + car.p_aux_w;
}

// Eq. (33): internal (chemical) battery power; dE_b/dt = -P_i (eq. 37).
template <typename T>
T battery_internal_power_w(const Car& car, const T& p_b) {
  return with_quadratic_loss(car.alpha_b_per_w, p_b);
}

}  // namespace pitwall::engine::physics
