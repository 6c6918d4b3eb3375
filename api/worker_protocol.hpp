#pragma once
// What `pitwall worker` speaks (the child side of api/worker_pool.hpp): one JSON task per line
// on stdin, JSON lines on stdout, one solve at a time (Ipopt here is not thread-safe).
//
//   {"kind": "lap_chain", "setup": {lap setup, api/lap_json.hpp}, "options": {lap options},
//    "points": [{"index", "fuel_j", "battery_delta_j", "mass_kg", "battery_init_j",
//                "battery_bounds"}, ...]}
//     -> {"type": "point", "index", "status", "reason", "lap_time_s" | null, "iterations",
//         "solve_time_s"} per point, in order, each solve warm-started from the last
//         converged one, then {"type": "result", "points": n}.
//   {"kind": "use_case", "use_case": "lap" | "plan" | "sweep" | "mpc_step" | "mpc_lap" |
//    "map_eval", "body": {the request body of that use case}, "workers": n (plan
//    post-evaluation)}
//     -> {"type": "result", "document": {the use case's Report.document}}. The body is read by
//         the use case's own *_request_from_json with source "request body", so problems name
//         "request body: <json/path>"; map_eval's body is {"map_id", "points", "derivatives"},
//         mpc_lap's {"definition", "measurement"} (an MPC session's race and one lap's
//         measurement, api/race_use_cases.hpp's mpc_lap_request_from_json: an MPC step whose
//         problems name the measurement's members).
//         A plan with "post_evaluate": true re-solves its laps in this worker's own children
//         (`<this binary> worker`), so the caller's worker stays the only Ipopt user here.
//   {"kind": "use_case", "use_case": "car_fit", "body": {car fit request body}}
//     -> {"type": "progress", "stage", "iteration", "cost"} at each stage's start and after each
//         refinement iteration, then {"type": "result", "document"} (api/car_fit_use_case.hpp).
//   {"kind": "sleep", "seconds": s (0..600)} -> {"type": "result"} after s seconds: a task that
//     holds a worker without solving, for tests of queues, time limits and cancellation.
//   Anything wrong with a task -> {"type": "error", "message", "problems": [...],
//     "class": "invalid" (bad input) | "infeasible" (physically impossible, e.g. a fuel load
//     that cannot finish the race) | "internal"}.
// The worker exits when stdin closes.
#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/map_grid.hpp"
#include "engine/lap/lap_problem.hpp"

namespace pitwall::api {

int run_worker(std::istream& in, std::ostream& out);

// Handles one task line and writes its answer lines (exposed for tests and for running a
// chain in-process when a single solve is all that is needed).
void handle_worker_task(const std::string& line, std::ostream& out);

// A chain of lap solves for one worker, each warm-started from the last converged one. With
// `nominal_answers_inactive_bounds` (map builds' battery-limit lines, which share ΔE_f, ΔE_b and
// m), a battery-bounded point is first looked up in the line's nominal lap: where the path
// bounds stay inactive that lap is the point's solution and no bounded solve runs
// (engine/lap/battery_bounds.hpp). Post-evaluation chains (one lap each) leave it off: there
// it would add a solve wherever a bound binds.
// The budget of a battery line's nominal solve: three times a point's, since it answers up to
// every point of the line (a failed one leaves them all to bounded solves, which on the rising
// branch fail the same way at twice the cost).
engine::LapOptions line_nominal_options(const engine::LapOptions& point_options);

// How a chain treats its points beyond plain warm-started solves.
struct ChainPolicy {
  // See above: battery-limit lines answered by their nominal lap where the bounds stay inactive.
  bool nominal_answers_inactive_bounds = false;
  // Map builds' nominal lines stop up the rising branch of Fig. 8: after a failure there, or
  // with a tangent bound once a lap prices fuel above 1 / P_f,max (api/rising_branch_stop.hpp).
  bool stop_after_rising_failure = false;
};

nlohmann::json lap_chain_task(const nlohmann::json& setup, const engine::LapOptions& options,
                              const std::vector<GridPoint>& points, ChainPolicy policy = {});

}  // namespace pitwall::api
