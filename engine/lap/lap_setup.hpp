#pragma once
// From a LapProblem to the NLP's data: interval geometry, speed caps of the variants, power
// limits, the initial guess, variable and row bounds (internal to engine/lap).
#include <vector>

#include "engine/lap/lap_guess.hpp"
#include "engine/lap/lap_nlp.hpp"
#include "engine/lap/lap_problem.hpp"

namespace pitwall::engine::lap {

PowerLimits power_limits(const Car& effective_car, const Regulations& rules);

// Per interval: whether the car runs Straight Mode there (2026 B7.1): under rules with active
// aero, for a car with a Straight Mode, on the intervals whose midpoint lies in one of the
// track's activation zones. All false otherwise (Corner Mode, the car's own aero).
std::vector<bool> straight_mode_schedule(const LapProblem& problem, const Car& effective_car);

struct ProblemData {
  std::vector<IntervalGeometry> geometry;  // interval i = [s_i, s_{i+1 mod n}]
  std::vector<double> v_cap_mps;           // per node: pit-lane limit of the variant, or none
  BrakeBalance bb;
  Scales sc;
  double r_wg_guess = 1.0;
  Guess guess;
};

ProblemData build_problem_data(const LapProblem& problem, const Car& effective_car,
                               const PowerLimits& limits);

// The regime each interval of a speed profile (node speeds) must have: braking where
// r = P_p + c_s P_e0 < 0 (at the problem's mass on each interval), i.e. where the car
// decelerates faster than coasting against the engine drag, which (22)-(23) and (51)-(55) allow
// only with the friction brakes on.
std::vector<signed char> regime_of_profile(const Car& effective_car, const ProblemData& data,
                                           const std::vector<double>& v_mps,
                                           const LapProblem& problem);

// The rows of the NLP for a problem and brake regimes (empty: phase 1, no (55) rows).
LayoutRows layout_rows(const LapProblem& problem, const PowerLimits& limits,
                       const std::vector<signed char>& regime);

// `regime`: one entry per interval, or empty for all kRegimeFree.
NlpSetup build_setup(const LapProblem& problem, const Car& effective_car, const PowerLimits& limits,
                     const ProblemData& data, const LapOptions& options,
                     const std::vector<signed char>& regime);

}  // namespace pitwall::engine::lap
