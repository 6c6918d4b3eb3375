#pragma once
// Post-evaluation of race plans (paper §VI, used for every comparison there): every lap of a
// plan is re-solved with the lap solver (Problem 2) at the plan's (ΔE_f, ΔE_b, m, E_b,init),
// so the race times reported are the solver's, not the map's own numbers, and the map's error
// on the plan is measured lap by lap.
//
// The solves run in worker processes (api/worker_pool.hpp, kind "lap_chain" of
// api/worker_protocol.hpp): laps are grouped by plan and lap kind (the lap solver's variant:
// normal, in-lap, out-lap), each group in race order is cut into chains, and each chain is
// solved in order by one worker, every lap warm-started from the last converged one. A worker
// that crashes or overruns its time limit fails the lap it was on; the rest of its chain is
// solved again in a new worker.
#include <chrono>
#include <cstddef>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/lap/lap_problem.hpp"
#include "engine/map/map_point.hpp"
#include "engine/race/race_solution.hpp"

namespace pitwall::api {

struct PostEvalLap {
  std::size_t plan = 0;  // the caller's tag: which plan the lap belongs to
  int lap = 0;           // race lap number
  engine::LapKind kind = engine::LapKind::kNormal;
  engine::MapInput input;  // ΔE_f, ΔE_b, m and E_b at the lap's start
  double map_lap_time_s = std::numeric_limits<double>::quiet_NaN();
};

// After each lap re-solved: laps answered (solved or failed) of the request's, and the time.
struct PostEvalProgress {
  std::size_t done = 0;
  std::size_t total = 0;
  double wall_time_s = 0.0;  // since the start
  double eta_s = 0.0;        // at the rate so far; 0 before the first lap
};

struct PostEvalRequest {
  std::vector<PostEvalLap> laps;
  // The lap solver's setup for each lap kind in use (track, car, rules, variant); the four
  // per-lap parameters are set from each lap's input. api/race_setup.hpp's lap_setup_for.
  std::map<engine::LapKind, engine::LapProblem> setups;
  engine::LapOptions options;
  std::vector<std::string> worker_command;  // e.g. {"/usr/bin/pitwall", "worker"}
  std::size_t workers = 0;                  // worker processes; 0: available_cpus()
  std::size_t chain_laps = 0;  // laps per chain; 0: each group spread evenly over the workers
  std::chrono::milliseconds task_timeout{std::chrono::minutes(20)};
  std::function<void(const PostEvalProgress&)> progress;  // empty: none
};

struct PostEvalResult {
  std::string status = "not_run";  // the lap solver's status name, or "worker_failure"
  std::string reason;
  double lap_time_s = std::numeric_limits<double>::quiet_NaN();  // NaN unless converged
  double error_s = std::numeric_limits<double>::quiet_NaN();     // map - solver
  int iterations = 0;
  double solve_time_s = 0.0;
  bool ok() const { return status == "optimal" || status == "acceptable"; }
};

struct PostEvaluation {
  std::vector<PostEvalResult> laps;  // in the order of the request's laps
  std::size_t failed = 0;
  std::size_t workers = 0;
  std::size_t chains = 0;
  double wall_time_s = 0.0;
};

// Throws InputError for a lap whose kind has no setup or whose inputs are not finite, and
// std::invalid_argument without a worker command. `cancelled` is polled.
PostEvaluation post_evaluate(
    const PostEvalRequest& request, const std::function<bool()>& cancelled = [] { return false; });

// The laps of a plan, tagged `plan`.
void add_plan_laps(PostEvalRequest& request, const engine::RacePlan& plan, std::size_t tag);

// One plan's figures: the solver's race time (NaN when a lap failed), the map's, and the map's
// error on the plan's laps.
struct PostEvalSummary {
  std::size_t laps = 0;
  std::size_t failed = 0;
  double race_time_s = std::numeric_limits<double>::quiet_NaN();
  double map_race_time_s = 0.0;
  double race_time_error_s = std::numeric_limits<double>::quiet_NaN();  // map - solver
  double max_abs_error_s = 0.0;
  double rms_error_s = 0.0;
  double mean_error_s = 0.0;
};
PostEvalSummary summarize_post_evaluation(const PostEvalRequest& request,
                                          const PostEvaluation& result, std::size_t tag);

// {"race_time_s", "map_race_time_s", "race_time_error_s", "max_abs_error_s", "rms_error_s",
//  "mean_error_s", "failed", "laps": [{"lap", "kind", "status", "reason", "solver_lap_time_s",
//  "map_lap_time_s", "error_s", "iterations", "solve_time_s"}]} for the laps tagged `tag`.
nlohmann::json post_evaluation_json(const PostEvalRequest& request, const PostEvaluation& result,
                                    std::size_t tag);

}  // namespace pitwall::api
