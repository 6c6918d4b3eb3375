#include "engine/race/mpc.hpp"

namespace pitwall::engine {

MpcUpdate mpc_update(const RaceSetup& setup, const RaceEvents& known,
                     const MpcMeasurement& measured, const RaceOptions& options,
                     const MpcUpdate* previous) {
  const RaceProblem problem = mpc_problem(setup, known, measured);
  RaceWarmStart warm;
  if (previous != nullptr && !previous->solution.plan.laps.empty()) {
    const int done = measured.lap - previous->solution.plan.laps.front().lap;
    if (done >= 0) warm = previous->solution.warm.shifted(done);
  }
  MpcUpdate out;
  out.solution = solve_race(problem, options, warm.empty() ? nullptr : &warm);
  if (!out.solution.plan.laps.empty())
    out.allocation = {out.solution.plan.laps.front().fuel_j,
                      out.solution.plan.laps.front().battery_delta_j};
  return out;
}

}  // namespace pitwall::engine
