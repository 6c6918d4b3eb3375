#pragma once
// One solved lap (Problem 2) as the map fit sees it, and the map's input vector.
#include <Eigen/Dense>

namespace pitwall::engine {

// A data point of §V. Nominal points were solved without the battery path bounds (40), (41)
// (an infinitely large battery), so their battery_init_j is not used; battery-limit points were
// solved with the bounds from the initial battery energy battery_init_j.
struct MapPoint {
  double fuel_j = 0.0;           // ΔE_f, fuel energy allocated to the lap
  double battery_delta_j = 0.0;  // ΔE_b, battery charge target over the lap (< 0: discharge)
  double mass_kg = 0.0;          // car mass m
  double battery_init_j = 0.0;   // E_b,init, battery energy at the start of the lap
  double lap_time_s = 0.0;       // T_lap from Problem 2
  bool nominal = true;           // true: solved without battery path bounds
  bool ok = true;                // false: infeasible or failed solve; excluded from the fit
  // true: not solved; lap_time_s is a lower bound on its lap time (a map build's tangent bound
  // of the rising branch beyond the far-rising cap, engine/lap/rising_tangent.hpp). The fit
  // holds the map above it as it does a far rising point (engine/map/branches.hpp); nothing
  // reads it as a lap time.
  bool lower_bound = false;
  // true: not solved and no data (a map build skipped it up the rising branch after a failure
  // there, api/rising_branch_stop.hpp); ok is false. Unlike a failed solve it cost nothing.
  bool skipped = false;
  // The lap solver's sensitivities at the point (LapSensitivities: the multipliers of the
  // fuel (36), battery (39) and mass constraints), in SI units: dT/dΔE_f (s/J), dT/dΔE_b (s/J),
  // dT/dm (s/kg). has_gradient is false where a solve gave none (a point stored before builds
  // kept them, a lower bound, a failed solve); the fit then uses the lap time alone.
  bool has_gradient = false;
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
  bool is_lap() const { return ok && !lower_bound; }        // a solved lap the fit may fit
  bool solved() const { return !skipped && !lower_bound; }  // the lap solver ran on it
};

// The map's four inputs in the order used by gradients and Hessians.
struct MapInput {
  double fuel_j = 0.0;
  double battery_delta_j = 0.0;
  double mass_kg = 0.0;
  double battery_init_j = 0.0;

  Eigen::Vector4d vector() const { return {fuel_j, battery_delta_j, mass_kg, battery_init_j}; }
};

inline constexpr int kMapInputs = 4;
inline constexpr const char* kMapInputNames[kMapInputs] = {"fuel_j", "battery_delta_j", "mass_kg",
                                                           "battery_init_j"};

// One smooth piece of the map (N1, N2, ΔT_lower, ΔT_upper) or the whole map: value, gradient
// and Hessian with respect to (ΔE_f, ΔE_b, m, E_b,init) in SI units.
struct PieceEval {
  double value = 0.0;
  Eigen::Vector4d gradient = Eigen::Vector4d::Zero();
  Eigen::Matrix4d hessian = Eigen::Matrix4d::Zero();
};

}  // namespace pitwall::engine
