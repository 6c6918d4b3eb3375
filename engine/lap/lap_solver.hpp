#pragma once
// The minimum-lap-time solver (Duhr et al. 2023, Problem 2): Ipopt on the NLP of
// engine/lap/lap_nlp.hpp, started from the QSS-style guess of lap_guess.hpp or from a previous
// solution's primal and dual values.
//
// Thread safety: Debian's Ipopt 3.11.9 with MUMPS is not thread-safe (two solves in threads of
// one process crash, even with a lock around the solve call). solve_lap therefore refuses a
// second solve while one is running in the same process: it returns LapStatus::kBusy at once.
// Run one solve per process at a time; the service uses worker processes.
#include "engine/lap/lap_problem.hpp"
#include "engine/lap/lap_solution.hpp"
#include "engine/model/ipopt_guard.hpp"

namespace pitwall::engine {

// solve_lap holds engine::IpoptSolveGuard (engine/model/ipopt_guard.hpp) for its whole run, so
// a second solve started meanwhile from another thread (lap or race) returns LapStatus::kBusy at
// once instead of entering MUMPS concurrently.
// Never throws for bad input: an invalid problem or options give LapStatus::kInvalidInput with
// the problems listed. `warm` may be null; a warm start that does not fit the problem (another
// sampling, variant or switch set) is ignored with a warning.
LapSolution solve_lap(const LapProblem& problem, const LapOptions& options = {},
                      const WarmStart* warm = nullptr);

}  // namespace pitwall::engine
