#pragma once
// The point-mass car of the QSS simulation at one mass: the largest propulsive and braking
// forces the envelope (46)-(50) and the power unit allow, and one integration step of the
// longitudinal equation (15) at those limits. Built on engine/model/physics.hpp so the QSS and
// the lap NLP share one model.
#include "engine/model/car.hpp"
#include "engine/model/regulations.hpp"

namespace pitwall::engine::qss {

// What the track looks like over one step (zero-order hold on the step's first sample).
struct StepGeometry {
  double ds_m = 0.0;
  double curvature_per_m = 0.0;
  double slope_rad = 0.0;
  // Active aero (engine/model/active_aero.hpp): the car's Straight-Mode factors on cd0 and on
  // the envelope's downforce terms; 1 in Corner Mode.
  double drag_factor = 1.0;
  double downforce_factor = 1.0;
};

class PointMass {
 public:
  // `car` must already have the regulation's switches applied (see effective_car).
  PointMass(const Car& car, const Regulations& rules, double mass_kg);

  const Car& car() const { return car_; }
  const Regulations& rules() const { return rules_; }
  double mass_kg() const { return mass_kg_; }
  double r_wg() const { return r_wg_; }
  double fuel_power_max_w() const { return p_f_max_w_; }
  double engine_power_max_w() const { return p_e_max_w_; }

  // Largest total PU power P_u = P_e + P_k at speed v (24): engine at full fuel power with
  // the best waste-gate, MGU-K at its deploy limit.
  double pu_power_max_w(double v_mps) const;
  // Fraction of a longitudinal half-axis left by the lateral force, sqrt(1 - (F_lat /
  // F_lat,max)^2) from (46)/(47); zero beyond the lateral limit.
  // The downforce and drag factors are active aero's (StepGeometry); 1: the car's own aero.
  double ellipse_factor(double v_mps, double curvature_per_m, double downforce_factor = 1.0) const;
  // Largest propulsive force F_p >= 0: wheel power c_s P_u / v (20), (22), within the
  // traction half-ellipse (46), (49).
  double drive_force_max_n(double v_mps, double curvature_per_m,
                           double downforce_factor = 1.0) const;
  // Largest braking force -F_p >= 0 within the braking half-ellipse (47), (50).
  double brake_force_max_n(double v_mps, double curvature_per_m,
                           double downforce_factor = 1.0) const;
  // Total resistance F_d (16)-(19).
  double drag_force_n(double v_mps, double curvature_per_m, double slope_rad,
                      double drag_factor = 1.0) const;

  // Speed at the end of a step driven at full propulsive force from v0 (RK4 in v^2 on (15)).
  double accelerate(double v0_mps, const StepGeometry& g) const;
  // Largest speed at the start of a step from which full braking reaches v1 at its end.
  double brake_backward(double v1_mps, const StepGeometry& g) const;

 private:
  Car car_;
  Regulations rules_;
  double mass_kg_;
  double r_wg_;
  double p_f_max_w_;
  double p_e_max_w_;
};

// The car as the regulation lets it run: an MGU-H the rules do not allow is switched off.
Car effective_car(const Car& car, const Regulations& rules);

}  // namespace pitwall::engine::qss
