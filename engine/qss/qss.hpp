#pragma once
// Quasi-steady-state (QSS) lap simulation: the forward-backward velocity profile on the
// paper's performance envelope (eqs. 42-50) with the power unit at full power and unlimited
// energy. It is the fast baseline lap and the lap NLP's initial guess.
#include <string>
#include <vector>

#include "engine/model/car.hpp"
#include "engine/model/regulations.hpp"
#include "engine/model/track.hpp"

namespace pitwall::engine {

struct QssOptions {
  double mass_kg = 0.0;  // car mass for this lap (car + driver + fuel on board)
  // Optional per-sample speed cap (same length as the track, or empty): used for the pit-lane
  // limit of in-laps and out-laps (eqs. 70-71).
  std::vector<double> speed_cap_mps;
  // A local speed minimum counts as an apex only if the speed rises by at least this much on
  // both sides before it falls lower (filters ripples of a noisy racing line).
  double apex_prominence_mps = 2.0;
};

// One local speed minimum of the lap (a corner apex).
struct QssApex {
  double s_m = 0.0;
  double v_mps = 0.0;
};

struct QssResult {
  double lap_time_s = 0.0;
  double top_speed_mps = 0.0;
  std::vector<QssApex> apexes;  // local minima of v(s), in order along the lap

  // Per-sample trajectories, at the track's samples s_m. Powers are those applied over the
  // step from sample i to i + 1.
  std::vector<double> v_mps;
  std::vector<double> t_s;
  std::vector<double> p_f_w;            // fuel power
  std::vector<double> p_k_w;            // MGU-K mechanical power (+ deploy, - harvest)
  std::vector<double> p_h_w;            // MGU-H power (<= 0)
  std::vector<double> p_brake_w;        // total friction brake power (>= 0)
  std::vector<double> p_brake_front_w;  // front friction brake power (>= 0)
  std::vector<double> p_brake_rear_w;   // rear friction brake power (>= 0)

  // Lap energy totals (trapezoid in time over each step).
  double fuel_j = 0.0;           // chemical fuel energy burned
  double es_to_k_j = 0.0;        // DC energy store -> MGU-K (deploy)
  double k_to_es_j = 0.0;        // DC energy MGU-K -> store (harvest)
  double mgu_h_j = 0.0;          // DC energy MGU-H -> store
  double battery_delta_j = 0.0;  // change of the store's energy, -integral of P_i (37)

  // The power unit's operating limits the lap was driven at.
  double r_wg = 0.0;                 // waste-gate position used (0 closed, 1 open)
  double fuel_power_max_w = 0.0;     // P_f,max (27)
  double engine_power_max_w = 0.0;   // eta_e(r_wg) P_f,max - P_e0 (28)
  double mgu_k_harvest_max_w = 0.0;  // |P_k| limit for harvest
  int iterations = 0;                // forward-backward sweeps until v(0) = v(S)
  std::vector<std::string> notes;    // model switches applied (e.g. MGU-H not allowed)
};

// Throws InputError when the options do not fit the track (mass not positive, speed cap of
// the wrong length) or the track is malformed. The result is periodic: v at s = 0 equals v at
// s = S.
QssResult simulate_qss(const Track& track, const Car& car, const Regulations& rules,
                       const QssOptions& options);

}  // namespace pitwall::engine
