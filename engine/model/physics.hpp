#pragma once
// The paper's model equations, written once and templated on the scalar type so that the QSS
// simulation (double), the lap NLP (double) and derivative tests (dual numbers / finite
// differences) evaluate exactly the same expressions. Equation numbers: Duhr et al. 2023.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "engine/model/car.hpp"
#include "engine/model/regulations.hpp"

namespace pitwall::engine::physics {

using std::abs;
using std::cos;
using std::sin;

// Eqs. (16)-(19): total resistance F_d = (cd0 + cd1 |gamma|) v^2 + m g sin(theta)
//                                         + c_roll m g cos(theta).
// The mass has its own scalar type M (double for the solvers; a dual number in the lap NLP's
// dT/dm), here and in the two functions below.
// drag_factor scales cd0 (2026 Straight Mode, Car::straight_mode; 1 in Corner Mode, exactly the
// car's value).
template <typename T, typename M = double>
T drag_force_n(const Car& car, const T& v, double curvature_per_m, double slope_rad,
               const M& mass_kg, double drag_factor = 1.0) {
  const double aero = car.cd0_kg_per_m * drag_factor + car.cd1_kg * std::abs(curvature_per_m);
  const double grade = car.gravity_mps2 * (std::sin(slope_rad) + car.c_roll * std::cos(slope_rad));
  return aero * v * v + mass_kg * grade;
}

// Eqs. (48)-(50): half-axis of the envelope at speed v for a car of mass m; downforce_factor
// scales its v^2 (downforce) term (2026 Straight Mode; 1 in Corner Mode).
template <typename T, typename M = double>
T envelope_force_n(const EnvelopeAxis& axis, const T& v, const M& mass_kg, double mass_nominal_kg,
                   double downforce_factor = 1.0) {
  return (axis.quadratic_n_s2_per_m2 * downforce_factor) * v * v + axis.linear_n_s_per_m * v +
         (axis.constant_n / mass_nominal_kg) * mass_kg;
}

// Eq. (42): lateral force for uniform circular motion on the racing line.
template <typename T, typename M = double>
T lateral_force_n(const T& v, double curvature_per_m, const M& mass_kg) {
  return mass_kg * curvature_per_m * v * v;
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

// Eqs. (28)-(29) in the lap NLP's variables: with w = r_wg P_f (the fuel power times the
// waste-gate opening), eta(r_wg) P_f = eta_closed P_f + (eta_open - eta_closed) w is linear in
// (P_f, w), so the bilinear waste-gate term disappears exactly. engine_power_w(car, P_f, w / P_f)
// equals engine_power_from_flows_w(car, P_f, w) for P_f > 0.
template <typename T>
T engine_power_from_flows_w(const Car& car, const T& p_f, const T& w) {
  return car.eta_e_wg_closed * p_f + (car.eta_e_wg_open - car.eta_e_wg_closed) * w - car.p_e0_w;
}
template <typename T>
T mgu_h_power_from_flows_w(const Car& car, const T& p_f, const T& w) {
  if (!car.has_mgu_h) return T(0.0);
  return car.eta_h_wg_closed * p_f + (car.eta_h_wg_open - car.eta_h_wg_closed) * w;
}

// Eqs. (31)-(33): quadratic loss model P_dc = alpha P^2 + P.
template <typename T>
T with_quadratic_loss(double alpha_per_w, const T& p) {
  return alpha_per_w * p * p + p;
}

// Eq. (30): battery terminal power P_b = P_k,dc + P_h,dc + P_aux.
template <typename T>
T battery_terminal_power_w(const Car& car, const T& p_k, const T& p_h) {
  return with_quadratic_loss(car.alpha_k_per_w, p_k) + with_quadratic_loss(car.alpha_h_per_w, p_h) +
         car.p_aux_w;
}

// Eq. (33): internal (chemical) battery power; dE_b/dt = -P_i (eq. 37).
template <typename T>
T battery_internal_power_w(const Car& car, const T& p_b) {
  return with_quadratic_loss(car.alpha_b_per_w, p_b);
}

// ---- Power-unit limits (double only: the deploy taper is piecewise linear). Shared by the QSS
// simulation and the lap NLP so that both see the same bounds.

// Shaft power P >= 0 whose DC power through (31), alpha P^2 + P, equals dc_w (deploy).
inline double shaft_power_for_dc_deploy_w(double alpha_per_w, double dc_w) {
  if (!std::isfinite(dc_w)) return dc_w;
  return 2.0 * dc_w / (1.0 + std::sqrt(1.0 + 4.0 * alpha_per_w * dc_w));
}

// Shaft power magnitude |P| (P <= 0) whose DC power through (31) equals -dc_w (harvest). The
// DC harvest of (31) peaks at 1 / (4 alpha) for |P| = 1 / (2 alpha); past that, more shaft
// power only adds loss, so that is the largest useful shaft power.
inline double shaft_power_for_dc_harvest_w(double alpha_per_w, double dc_w) {
  if (!std::isfinite(dc_w)) return dc_w;
  const double disc = 1.0 - 4.0 * alpha_per_w * dc_w;
  if (disc <= 0.0) return 1.0 / (2.0 * alpha_per_w);
  return 2.0 * dc_w / (1.0 + std::sqrt(disc));
}

// The regulation's speed-dependent deploy limit (2026 C5.2.8), at the regulation's measuring
// point; infinite when the set has no taper.
inline double deploy_taper_limit_w(const Regulations& rules, double v_mps) {
  const auto& pts = rules.mgu_k_deploy_taper;
  if (pts.empty()) return std::numeric_limits<double>::infinity();
  if (v_mps <= pts.front().v_mps) return pts.front().p_max_w;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    if (v_mps <= pts[i].v_mps) {
      const double w = (v_mps - pts[i - 1].v_mps) / (pts[i].v_mps - pts[i - 1].v_mps);
      return pts[i - 1].p_max_w + w * (pts[i].p_max_w - pts[i - 1].p_max_w);
    }
  }
  return pts.back().p_max_w;
}

// The smooth hinge w log(1 + exp(x / w)) (softplus): max(0, x) within w ln 2 at x = 0 and to
// within w e^(-|x| / w) away from it, with derivatives of every order.
inline double smooth_hinge(double x, double w) {
  const double z = x / w;
  return z > 0.0 ? x + w * std::log1p(std::exp(-z)) : w * std::log1p(std::exp(z));
}

// The deploy taper as the lap NLP needs it, with second derivatives in the speed: the
// piecewise-linear table p(v) written as p_0 + sum_j s_j max(0, v - v_j) (s_j the change of
// slope at point j), each hinge replaced by smooth_hinge of width width_mps. The smooth limit
// lies within width_mps ln 2 |s_j| of the table at point j, below it where the table bends
// down and above it where it bends up (the end of the taper at 0 W), and on it elsewhere.
struct SmoothDeployTaper {
  struct Hinge {
    double v_mps, slope_change_w_per_mps;
  };
  double p0_w = 0.0;
  std::vector<Hinge> hinges;
  double width_mps = 0.25;
  bool at_dc = false;  // the rules measure the limit at the DC terminal (31)
  bool empty() const { return hinges.empty(); }
};

// Of any speed-power table of the rules (the taper (i), the Overtake curve (ii)).
inline SmoothDeployTaper smooth_deploy_taper(const std::vector<SpeedPowerPoint>& pts, bool at_dc,
                                             double width_mps) {
  SmoothDeployTaper t;
  t.width_mps = width_mps;
  t.at_dc = at_dc;
  if (pts.empty()) return t;
  t.p0_w = pts.front().p_max_w;
  double slope = 0.0;  // flat below the first point, as deploy_taper_limit_w
  for (std::size_t j = 0; j < pts.size(); ++j) {
    const double next = j + 1 < pts.size() ? (pts[j + 1].p_max_w - pts[j].p_max_w) /
                                                 (pts[j + 1].v_mps - pts[j].v_mps)
                                           : 0.0;  // flat beyond the last point
    if (next != slope) t.hinges.push_back({pts[j].v_mps, next - slope});
    slope = next;
  }
  return t;
}

inline SmoothDeployTaper smooth_deploy_taper(const Regulations& rules, double width_mps) {
  return smooth_deploy_taper(rules.mgu_k_deploy_taper,
                             rules.mgu_k_limit_point == PowerMeasurePoint::kDc, width_mps);
}

template <typename T>
T smooth_deploy_taper_w(const SmoothDeployTaper& t, const T& v_mps) {
  T p = T(t.p0_w);
  for (const auto& h : t.hinges)
    p = p + h.slope_change_w_per_mps * smooth_hinge(v_mps - h.v_mps, t.width_mps);
  return p;
}

// Largest MGU-K shaft power for deploy (P_k >= 0) at speed v: the car's hardware limit and the
// regulation's limit (and taper), converted to the shaft when the rules measure at DC.
inline double mgu_k_deploy_limit_w(const Car& car, const Regulations& rules, double v_mps) {
  double rule_w = std::min(rules.mgu_k_power_max_w, deploy_taper_limit_w(rules, v_mps));
  if (rules.mgu_k_limit_point == PowerMeasurePoint::kDc) {
    rule_w = shaft_power_for_dc_deploy_w(car.alpha_k_per_w, rule_w);
  }
  return std::max(0.0, std::min(car.mgu_k_power_max_w, rule_w));
}

// Largest MGU-K shaft power magnitude for harvest (P_k <= 0).
inline double mgu_k_harvest_limit_w(const Car& car, const Regulations& rules) {
  double rule_w = rules.mgu_k_power_max_w;
  if (rules.mgu_k_limit_point == PowerMeasurePoint::kDc) {
    rule_w = shaft_power_for_dc_harvest_w(car.alpha_k_per_w, rule_w);
  }
  double limit = std::min(car.mgu_k_power_max_w, rule_w);
  if (car.alpha_k_per_w > 0.0) limit = std::min(limit, 1.0 / (2.0 * car.alpha_k_per_w));
  return std::max(0.0, limit);
}

// The waste-gate position (0 or 1: eta_e is linear in r_wg) that gives the most engine power
// at full fuel power; on a tie, the one that harvests more with the MGU-H.
inline double wastegate_for_max_power(const Car& car) {
  if (car.eta_e_wg_open > car.eta_e_wg_closed) return 1.0;
  if (car.eta_e_wg_open < car.eta_e_wg_closed) return 0.0;
  return eta_h(car, 1.0) < eta_h(car, 0.0) ? 1.0 : 0.0;
}

// Eqs. (42) = (48): the speed at which the lateral force of uniform circular motion uses the
// whole lateral half-axis, m v^2 |gamma| = c1 v^2 + c2 v + c3 m / m_nom, i.e. the positive root
// of (m |gamma| - c1) v^2 - c2 v - c3 m / m_nom = 0. Infinite where downforce grows faster than
// the required lateral force (m |gamma| <= c1), e.g. on a straight.
inline double lateral_speed_limit_mps(const Car& car, double curvature_per_m, double mass_kg,
                                      double downforce_factor = 1.0) {
  const double a =
      mass_kg * std::abs(curvature_per_m) - car.lateral.quadratic_n_s2_per_m2 * downforce_factor;
  const double b = car.lateral.linear_n_s_per_m;
  const double c = car.lateral.constant_n * (mass_kg / car.mass_nominal_kg);
  if (a <= 0.0) return std::numeric_limits<double>::infinity();
  // a > 0 and c > 0, so the discriminant exceeds b^2 and exactly one root is positive; pick
  // the form of it that does not cancel for the sign of b.
  const double root = std::sqrt(b * b + 4.0 * a * c);
  return b >= 0.0 ? (b + root) / (2.0 * a) : 2.0 * c / (root - b);
}

}  // namespace pitwall::engine::physics
