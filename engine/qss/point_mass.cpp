#include "engine/qss/point_mass.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/model/physics.hpp"

namespace pitwall::engine::qss {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// RK4 for w = v^2 over a step of length ds, dw/ds = rate(v). w is kept >= 0 at the stages:
// the car cannot run backwards, and the stage only probes the slope.
template <typename Rate>
double rk4_speed(double v0, double ds, Rate rate) {
  auto f = [&](double w) { return rate(std::sqrt(std::max(w, 0.0))); };
  const double w0 = v0 * v0;
  const double k1 = f(w0);
  const double k2 = f(w0 + 0.5 * ds * k1);
  const double k3 = f(w0 + 0.5 * ds * k2);
  const double k4 = f(w0 + ds * k3);
  const double w1 = w0 + ds / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  return std::sqrt(std::max(w1, 0.0));
}

}  // namespace

Car effective_car(const Car& car, const Regulations& rules) {
  Car out = car;
  out.has_mgu_h = car.has_mgu_h && rules.mgu_h_allowed;
  return out;
}

PointMass::PointMass(const Car& car, const Regulations& rules, double mass_kg)
    : car_(car), rules_(rules), mass_kg_(mass_kg) {
  r_wg_ = physics::wastegate_for_max_power(car_);
  p_f_max_w_ = engine::fuel_power_max_w(rules_, car_.h_lhv_j_per_kg);
  p_e_max_w_ = physics::engine_power_w(car_, p_f_max_w_, r_wg_);
}

double PointMass::pu_power_max_w(double v_mps) const {
  return p_e_max_w_ + physics::mgu_k_deploy_limit_w(car_, rules_, v_mps);
}

double PointMass::ellipse_factor(double v_mps, double curvature_per_m,
                                 double downforce_factor) const {
  const double lat = physics::lateral_force_n(v_mps, std::abs(curvature_per_m), mass_kg_);
  const double lat_max = physics::envelope_force_n(car_.lateral, v_mps, mass_kg_,
                                                   car_.mass_nominal_kg, downforce_factor);
  const double r = lat / lat_max;
  return r >= 1.0 ? 0.0 : std::sqrt(1.0 - r * r);
}

double PointMass::drive_force_max_n(double v_mps, double curvature_per_m,
                                    double downforce_factor) const {
  const double grip = physics::envelope_force_n(car_.traction, v_mps, mass_kg_,
                                                car_.mass_nominal_kg, downforce_factor) *
                      ellipse_factor(v_mps, curvature_per_m, downforce_factor);
  const double wheel_power = car_.c_s * pu_power_max_w(v_mps);
  const double from_power = v_mps > 0.0 ? wheel_power / v_mps : kInf;
  return std::max(0.0, std::min(grip, from_power));
}

double PointMass::brake_force_max_n(double v_mps, double curvature_per_m,
                                    double downforce_factor) const {
  return physics::envelope_force_n(car_.braking, v_mps, mass_kg_, car_.mass_nominal_kg,
                                   downforce_factor) *
         ellipse_factor(v_mps, curvature_per_m, downforce_factor);
}

double PointMass::drag_force_n(double v_mps, double curvature_per_m, double slope_rad,
                               double drag_factor) const {
  return physics::drag_force_n(car_, v_mps, curvature_per_m, slope_rad, mass_kg_, drag_factor);
}

double PointMass::accelerate(double v0_mps, const StepGeometry& g) const {
  // (15) in w = v^2: dw/ds = 2 (F_p - F_d) / m.
  return rk4_speed(v0_mps, g.ds_m, [&](double v) {
    return 2.0 *
           (drive_force_max_n(v, g.curvature_per_m, g.downforce_factor) -
            drag_force_n(v, g.curvature_per_m, g.slope_rad, g.drag_factor)) /
           mass_kg_;
  });
}

double PointMass::brake_backward(double v1_mps, const StepGeometry& g) const {
  // Integrating (15) backwards in s at full braking: dw/d(-s) = 2 (F_brk + F_d) / m.
  return rk4_speed(v1_mps, g.ds_m, [&](double v) {
    return 2.0 *
           (brake_force_max_n(v, g.curvature_per_m, g.downforce_factor) +
            drag_force_n(v, g.curvature_per_m, g.slope_rad, g.drag_factor)) /
           mass_kg_;
  });
}

}  // namespace pitwall::engine::qss
