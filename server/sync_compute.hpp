#pragma once
// Running a use case in a solver worker and waiting for it: the path of every synchronous
// request (laps, plans, sweeps, MPC steps, map evaluations) and of the jobs' solver tasks.
// Outcomes map to HTTP: queue full -> 503 overloaded with Retry-After, deadline -> 504 timeout
// (the worker was killed), bad input -> 400, physically impossible -> 422 infeasible, a worker
// that died -> 422 solver-failed.
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "server/context.hpp"

namespace pitwall::server {

struct UseCaseCall {
  std::string use_case;  // lap | plan | sweep | mpc_step | mpc_lap | map_eval
  nlohmann::json body;
  double time_limit_s = 120.0;  // <= 0: no deadline (jobs)
  std::size_t workers = 1;      // plan post-evaluation workers
  // Jobs: polled while waiting; true cancels the task (its worker is killed).
  std::function<bool()> cancelled;
  // Jobs: wait for room in the queue (polling `cancelled`) instead of answering 503.
  bool wait_for_room = false;
};

// The use case's document. Throws HttpError for every failure.
nlohmann::json run_use_case(Context& ctx, const UseCaseCall& call);

// Throws 422 solver-failed when a use case document says its solve failed (a lap that did not
// converge, a race plan that is not ok).
void require_solved(const std::string& use_case, const nlohmann::json& document);

}  // namespace pitwall::server
