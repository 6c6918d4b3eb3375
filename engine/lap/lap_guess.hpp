#pragma once
// The lap NLP's initial guess: the quasi-steady-state lap (full power, unlimited energy) on the
// NLP's own discretisation. The speed profile is the fastest one that satisfies the NLP's grip
// constraints (46)-(47) at both ends of every interval and its power limit, found by periodic
// forward-backward sweeps as in engine/qss; the controls then produce exactly that profile
// under (22)-(29) and the brake balance (51)-(55). So the guess is feasible for every
// interval row, and only the lap sums (fuel, battery, per-lap MGU-K energy) are left to Ipopt.
// Deterministic: same inputs, same guess.
#include <vector>

#include "engine/lap/lap_model.hpp"

namespace pitwall::engine::lap {

struct GuessInputs {
  const Car* car = nullptr;  // effective car
  BrakeBalance bb;
  bool brake_balance = true;
  const std::vector<IntervalGeometry>* geometry = nullptr;  // one per interval (= node)
  std::vector<double> v_cap_mps;                            // per node (pit lane, bounds)
  double mass_kg = 0.0;
  double fuel_power_max_w = 0.0;
  double deploy_max_w = 0.0;   // MGU-K shaft deploy limit
  double harvest_max_w = 0.0;  // MGU-K shaft harvest limit (magnitude)
  double r_wg = 1.0;           // waste-gate position while driving
};

struct Guess {
  std::vector<double> v_mps;  // nodes
  // Interval controls.
  std::vector<double> p_f_w, w_w, p_k_plus_w, p_k_minus_w;
  std::vector<double> brakes_w;  // total friction brake power P_brk,f + P_brk,r
  double lap_time_s = 0.0;
  double fuel_j = 0.0;
  int sweeps = 0;
};

// The largest speed at node j at which the lateral force alone stays inside both half-ellipses
// (F_lat <= F_lat,max, from (42) and (48)), slightly inside so that the guess is strict;
// `downforce` is the node's active-aero factor (IntervalGeometry::downforce0_factor).
double lateral_cap_mps(const Car& car, double curvature_per_m, double mass_kg, double downforce);

Guess make_initial_guess(const GuessInputs& in);

}  // namespace pitwall::engine::lap
