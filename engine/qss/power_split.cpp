#include "engine/qss/power_split.hpp"

#include <algorithm>

#include "engine/model/physics.hpp"

namespace pitwall::engine::qss {

PowerSplit split_power(const PointMass& car, double p_p_w, double v_mps) {
  const Car& c = car.car();
  PowerSplit out;
  const double p_u = p_p_w / c.c_s;  // (22) without friction braking
  if (p_u >= -c.p_e0_w) {
    // Driving or coasting: MGU-K first (unlimited energy), then fuel. P_k >= 0 here, so
    // (52) holds with eps = P_e + P_e0 + P_k >= 0 and no friction braking.
    out.p_k_w = std::min(physics::mgu_k_deploy_limit_w(c, car.rules(), v_mps), p_u + c.p_e0_w);
    out.p_e_w = p_u - out.p_k_w;
    const double eta = physics::eta_e(c, car.r_wg());
    // (28) inverted. The clamp to [0, P_f,max] (26), (27) only absorbs rounding: the speed
    // profile never asks for more than full power, and P_u + P_e0 >= P_k here.
    const double p_f = eta > 0.0 ? (out.p_e_w + c.p_e0_w) / eta : 0.0;
    out.p_f_w = std::clamp(p_f, 0.0, car.fuel_power_max_w());
    out.p_e_w = physics::engine_power_w(c, out.p_f_w, car.r_wg());
    out.p_h_w = physics::mgu_h_power_w(c, out.p_f_w, car.r_wg());
    return out;
  }
  // Braking with the fuel off: P_e = -P_e0, so (52) with eps = 0 reads
  //   P_brk,r - P_k = k_tot P_brk,f,   with P_k <= 0,
  // and (55) P_brk,f >= k_fric P_brk,r holds for any harvest because k_tot k_fric <= 1.
  // D = -P_p = c_s P_e0 - c_s P_k + P_brk,f + P_brk,r is the braking power needed.
  const double d = -p_p_w;
  const double k_tot = c.k_bb_tot;
  const double h_max = physics::mgu_k_harvest_limit_w(c, car.rules());
  out.p_f_w = 0.0;
  out.p_e_w = -c.p_e0_w;
  // Full harvest |P_k| = h_max needs P_brk,r = k_tot P_brk,f - h_max >= 0.
  const double front_full = (d - c.c_s * c.p_e0_w + (1.0 - c.c_s) * h_max) / (1.0 + k_tot);
  if (k_tot * front_full >= h_max) {
    out.p_brake_front_w = front_full;
    out.p_brake_rear_w = k_tot * front_full - h_max;
    out.p_k_w = -h_max;
  } else {
    // Light braking: the rear axle brakes by the MGU-K alone, |P_k| = k_tot P_brk,f.
    out.p_brake_front_w = (d - c.c_s * c.p_e0_w) / (1.0 + c.c_s * k_tot);
    out.p_brake_rear_w = 0.0;
    out.p_k_w = -k_tot * out.p_brake_front_w;
  }
  return out;
}

}  // namespace pitwall::engine::qss
