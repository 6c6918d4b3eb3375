#pragma once
// How the power unit and the brakes produce a given propulsive force at one sample: the
// split of the wheel power between engine, MGU-K and friction brakes under the brake-by-wire
// constraints (51)-(55), with the MGU-K deploying and harvesting at its limit (QSS:
// unlimited energy).
#include "engine/qss/point_mass.hpp"

namespace pitwall::engine::qss {

struct PowerSplit {
  double p_f_w = 0.0;  // fuel power (25)
  double p_e_w = 0.0;  // engine power (28)
  double p_k_w = 0.0;  // MGU-K shaft power, + deploy
  double p_h_w = 0.0;  // MGU-H power (29), <= 0
  double p_brake_front_w = 0.0;
  double p_brake_rear_w = 0.0;
};

// The split that gives propulsive power p_p_w = F_p v (22) at speed v. Driving (P_u =
// P_p / c_s >= -P_e0): MGU-K at its deploy limit, the engine supplies the rest. Braking
// (fuel off, P_e = -P_e0): harvest at the MGU-K limit as far as (52) with eps = 0 allows
// (rear friction brake >= 0), the rest on the friction brakes in the ratio (51).
PowerSplit split_power(const PointMass& car, double p_p_w, double v_mps);

}  // namespace pitwall::engine::qss
