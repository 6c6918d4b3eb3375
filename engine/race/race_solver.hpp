#pragma once
// The minimum-race-time solver (Problem 1 with the map as (63)-(65)): validation, the exact
// feasibility check of race_feasibility.hpp, then Ipopt with exact first and second derivatives
// from the lap models' pieces.
//
// Thread safety: Debian's Ipopt 3.11.9 with MUMPS is not thread-safe. solve_race refuses a
// second solve while one runs in the same process (RaceStatus::kBusy). Note that the lap
// solver (engine/lap) keeps its own flag, so a lap solve and a race solve in two threads of one
// process are not kept apart: run one solve of any kind per process at a time.
#include "engine/race/race_problem.hpp"
#include "engine/race/race_solution.hpp"

namespace pitwall::engine {

// Throws InputError for bad input (validate_race_problem). An infeasible problem is returned
// as RaceStatus::kInfeasible naming the binding constraint (and, for fuel, the least fuel load
// that finishes), never as a plan. `warm` may be null or empty; one whose shape does not match
// (other lap count) is ignored with a warning in plan.warnings.
RaceSolution solve_race(const RaceProblem& problem, const RaceOptions& options = {},
                        const RaceWarmStart* warm = nullptr);

// KKT residuals of a solution, recomputed from the lap models at the returned primal and dual
// values (independently of Ipopt's own measures), in the NLP's internal units (energies in MJ).
struct RaceKkt {
  double stationarity = 0.0;     // max |∇f + J'λ - z_l + z_u| over the free variables
  double primal = 0.0;           // max violation of the rows and bounds
  double complementarity = 0.0;  // max |z_l (x - x_l)|, |z_u (x_u - x)|, |λ_j g_j| (inequalities)
  double dual_sign = 0.0;        // max violation of z >= 0 and of the inequality multipliers' sign
};
RaceKkt race_kkt_residuals(const RaceProblem& problem, const RaceSolution& solution);

}  // namespace pitwall::engine
