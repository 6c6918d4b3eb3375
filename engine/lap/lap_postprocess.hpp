#pragma once
// From the solver's final point (NlpResult) to a LapSolution: physical trajectories, energy totals,
// residuals of the constraints, sensitivities, the warm start, and a reason for every status
// (internal to engine/lap).
#include "engine/lap/lap_nlp.hpp"
#include "engine/lap/lap_problem.hpp"
#include "engine/lap/lap_setup.hpp"
#include "engine/lap/lap_solution.hpp"

namespace pitwall::engine::lap {

// The brake-balance check of a phase-1 solution (no (55) coupling): the largest natural
// residual min(B, (55) violation) in W of the vanishing constraint "B = 0 or (55)", and the
// regime each interval must have by the sign of r = P_p + c_s P_e0 (lap_setup.hpp).
struct BrakeCheck {
  double residual_w = 0.0;
  // The lap's energy of those residuals, sum_i min(B, (55) violation)^+ dt_i: how much of the
  // PU's work against the brakes phase 2 must move elsewhere.
  double residual_j = 0.0;
  std::vector<signed char> regime;
};
BrakeCheck check_brake_balance(const LapProblem& problem, const Car& effective_car,
                               const ProblemData& data, const LapNlp& nlp, const NlpResult& result);

// Whether (55) is active on any braking interval of a regime-fixed solution (within 1 W).
bool brake_balance_binds(const Car& effective_car, const ProblemData& data,
                         const std::vector<signed char>& regime, const LapNlp& nlp,
                         const NlpResult& result);

// The regimes of a regime-fixed solution with each braking interval on which it applies no
// more than idle_w of friction braking set to not braking; empty when there is none. Such an
// interval has r < 0 forced by its (55) row while its lap would rather not decelerate there:
// the free-fuel lap's phase 1 (fuel burned against the brakes for the MGU-H at no cost) starts
// each braking zone an interval early, and phase 2 would keep that.
std::vector<signed char> without_idle_braking(const ProblemData& data,
                                              const std::vector<signed char>& regime,
                                              const LapNlp& nlp, const NlpResult& result,
                                              double idle_w);

// Fills everything but the Ipopt diagnostics already set by the caller; keeps sol.status and
// writes sol.reason (for kInfeasible: the violated limit with its numbers).
void postprocess(const LapProblem& problem, const Car& effective_car, const ProblemData& data,
                 const LapNlp& nlp, const NlpResult& result, LapSolution& sol);

}  // namespace pitwall::engine::lap
