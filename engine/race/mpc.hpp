#pragma once
// The shrinking-horizon MPC of §VI-E: at the start of lap k, Problem 3 over laps k..N from the
// measured states and the events known so far; the allocation of lap k is applied, the rest is
// the plan. A warm start from the previous update is shifted by the laps done since.
#include "engine/race/race_events.hpp"
#include "engine/race/race_plan.hpp"
#include "engine/race/race_solver.hpp"

namespace pitwall::engine {

struct MpcUpdate {
  Allocation allocation;  // ΔE_f[k], ΔE_b[k] to apply in lap k (valid when solution.ok())
  RaceSolution solution;  // the plan for laps k..N, status and diagnostics
};

// Throws InputError for bad input (see mpc_problem). `previous` may be null: the warm start
// is then cold; otherwise it is the update of an earlier lap (shifted here).
MpcUpdate mpc_update(const RaceSetup& setup, const RaceEvents& known,
                     const MpcMeasurement& measured, const RaceOptions& options = {},
                     const MpcUpdate* previous = nullptr);

}  // namespace pitwall::engine
