#include "api/post_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include "api/cpu_budget.hpp"
#include "api/lap_json.hpp"
#include "api/map_grid.hpp"
#include "api/worker_pool.hpp"
#include "api/worker_protocol.hpp"
#include "engine/model/error.hpp"

namespace pitwall::api {
namespace {

using engine::InputError;
using nlohmann::json;

// One worker task: laps (indices into the request) of one kind, in race order.
struct Chain {
  engine::LapKind kind = engine::LapKind::kNormal;
  std::vector<std::size_t> laps;
};

std::vector<Chain> make_chains(const PostEvalRequest& req, std::size_t workers) {
  // Groups by (plan, kind), each in race order: neighbouring laps have neighbouring inputs,
  // so warm starts along a chain are good ones.
  std::map<std::pair<std::size_t, int>, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < req.laps.size(); ++i) {
    groups[{req.laps[i].plan, static_cast<int>(req.laps[i].kind)}].push_back(i);
  }
  std::size_t length = req.chain_laps;
  if (length == 0) {
    const std::size_t total = req.laps.size();
    length = std::max<std::size_t>(1, (total + workers - 1) / workers);
  }
  std::vector<Chain> chains;
  for (auto& [key, laps] : groups) {
    std::stable_sort(laps.begin(), laps.end(), [&](std::size_t a, std::size_t b) {
      return req.laps[a].lap < req.laps[b].lap;
    });
    const std::size_t pieces = (laps.size() + length - 1) / length;
    for (std::size_t p = 0; p < pieces; ++p) {
      // Even pieces: sizes differ by at most one lap.
      const std::size_t b = p * laps.size() / pieces, e = (p + 1) * laps.size() / pieces;
      Chain c;
      c.kind = static_cast<engine::LapKind>(key.second);
      c.laps.assign(laps.begin() + static_cast<long>(b), laps.begin() + static_cast<long>(e));
      chains.push_back(std::move(c));
    }
  }
  return chains;
}

double snap(double v, double lo, double hi) {
  constexpr double kRoundOffJ = 1.0;
  if (v < lo && v > lo - kRoundOffJ) return lo;
  if (v > hi && v < hi + kRoundOffJ) return hi;
  return v;
}

std::string chain_task(const PostEvalRequest& req, const std::map<int, json>& setups,
                       const Chain& chain) {
  std::vector<GridPoint> points;
  const auto& setup = req.setups.at(chain.kind);
  const bool bounds = setup.variant.battery_path_bounds;
  const double window_j = setup.rules.battery_window_j;
  for (const std::size_t i : chain.laps) {
    const auto& in = req.laps[i].input;
    // A plan that empties or fills the battery ends a lap at the window's edge up to round-off
    // (-4e-16 MJ); the lap solver's bounds (40)-(41) are exact, so snap what is within 1 J.
    const double init_j = snap(in.battery_init_j, 0.0, window_j);
    const double end_j = snap(init_j + in.battery_delta_j, 0.0, window_j);
    points.push_back(
        {static_cast<std::int64_t>(i), bounds, in.fuel_j, end_j - init_j, in.mass_kg, init_j});
  }
  return lap_chain_task(setups.at(static_cast<int>(chain.kind)), req.options, points).dump();
}

}  // namespace

PostEvaluation post_evaluate(const PostEvalRequest& req, const std::function<bool()>& cancelled) {
  if (req.worker_command.empty()) throw std::invalid_argument("post_evaluate: no worker command");
  const auto started = std::chrono::steady_clock::now();
  std::vector<engine::FieldProblem> problems;
  for (std::size_t i = 0; i < req.laps.size(); ++i) {
    const auto& l = req.laps[i];
    const std::string f = "post_evaluation.laps[" + std::to_string(i) + "]";
    if (!req.setups.count(l.kind))
      problems.push_back(
          {f + ".kind",
           std::string("no lap solver setup for ") + engine::lap_kind_name(l.kind) + " laps",
           "a setup for every lap kind"});
    const auto v = l.input.vector();
    if (!v.allFinite()) problems.push_back({f + ".input", "is not finite", "finite numbers"});
  }
  if (!problems.empty()) throw InputError(problems);

  PostEvaluation out;
  out.laps.resize(req.laps.size());
  if (req.laps.empty()) return out;
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t answered_laps = 0;
  const auto report = [&] {
    if (!req.progress) return;
    PostEvalProgress p;
    p.done = std::min(++answered_laps, req.laps.size());
    p.total = req.laps.size();
    p.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    p.eta_s = p.wall_time_s * static_cast<double>(p.total - p.done) / static_cast<double>(p.done);
    req.progress(p);
  };
  std::map<int, json> setups;
  for (const auto& [kind, setup] : req.setups)
    setups[static_cast<int>(kind)] = lap_setup_to_json(setup);

  const std::size_t hardware = available_cpus();
  const std::size_t workers = req.workers ? req.workers : hardware;
  std::vector<Chain> pending = make_chains(req, workers);
  out.chains = pending.size();
  WorkerPoolOptions options;
  options.argv = req.worker_command;
  options.task_timeout = req.task_timeout;

  // Rounds: a chain whose worker died is resumed after the lap it was on (that lap fails with
  // the reason), so one lap that crashes the solver cannot stop the others.
  while (!pending.empty() && !cancelled()) {
    options.workers = std::min(workers, pending.size());
    out.workers = std::max(out.workers, options.workers);
    WorkerPool pool(options);
    std::vector<std::string> tasks;
    for (const auto& c : pending) tasks.push_back(chain_task(req, setups, c));
    std::vector<std::size_t> answered(pending.size(), 0);
    std::map<std::size_t, std::string> crashed;  // chain -> why its worker ended
    std::map<std::size_t, std::string> refused;  // chain -> the worker's error message
    pool.run(
        tasks,
        [&](const WorkerLine& line) {
          const auto msg = json::parse(line.json, nullptr, false);
          if (!msg.is_object()) return;
          const auto type = msg.value("type", std::string());
          const Chain& c = pending[line.task];
          if (type == "point") {
            const std::size_t k = answered[line.task];
            if (k >= c.laps.size()) return;
            const std::size_t i = c.laps[k];
            if (msg.value("index", std::int64_t{-1}) != static_cast<std::int64_t>(i)) {
              crashed[line.task] =
                  "worker answered lap " + msg.value("index", json()).dump() + " out of order";
              return;
            }
            PostEvalResult& r = out.laps[i];
            r.status = msg.value("status", std::string("unknown"));
            r.reason = msg.value("reason", std::string());
            if (msg.contains("lap_time_s") && msg["lap_time_s"].is_number())
              r.lap_time_s = msg["lap_time_s"].get<double>();
            r.iterations = msg.value("iterations", 0);
            r.solve_time_s = msg.value("solve_time_s", 0.0);
            if (!r.ok()) r.lap_time_s = std::numeric_limits<double>::quiet_NaN();
            r.error_s = req.laps[i].map_lap_time_s - r.lap_time_s;
            ++answered[line.task];
            report();
          } else if (type == "error") {
            refused[line.task] = msg.value("message", std::string("worker error"));
          }
        },
        [&](const WorkerFailure& f) { crashed[f.task] = f.reason; }, cancelled);
    std::vector<Chain> next;
    for (std::size_t t = 0; t < pending.size(); ++t) {
      const Chain& c = pending[t];
      const std::size_t k = answered[t];
      if (k >= c.laps.size()) continue;
      if (const auto it = refused.find(t); it != refused.end()) {
        // The task itself was bad: the same task would fail again.
        for (std::size_t j = k; j < c.laps.size(); ++j) {
          out.laps[c.laps[j]].status = "worker_error";
          out.laps[c.laps[j]].reason = it->second;
        }
        continue;
      }
      if (const auto it = crashed.find(t); it != crashed.end()) {
        out.laps[c.laps[k]].status = "worker_failure";
        out.laps[c.laps[k]].reason = it->second;
        Chain rest{c.kind, {c.laps.begin() + static_cast<long>(k) + 1, c.laps.end()}};
        if (!rest.laps.empty()) next.push_back(std::move(rest));
      }
    }
    pending = std::move(next);
  }
  for (const auto& r : out.laps)
    if (!r.ok()) ++out.failed;
  out.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return out;
}

void add_plan_laps(PostEvalRequest& request, const engine::RacePlan& plan, std::size_t tag) {
  for (const auto& l : plan.laps) {
    PostEvalLap p;
    p.plan = tag;
    p.lap = l.lap;
    p.kind = l.kind;
    p.input = {l.fuel_j, l.battery_delta_j, l.mass_kg, l.battery_j};
    p.map_lap_time_s = l.lap_time_s;
    request.laps.push_back(p);
  }
}

PostEvalSummary summarize_post_evaluation(const PostEvalRequest& req, const PostEvaluation& res,
                                          std::size_t tag) {
  PostEvalSummary s;
  double solver = 0.0, sum_error = 0.0, sum_sq = 0.0;
  std::size_t measured = 0;
  for (std::size_t i = 0; i < req.laps.size(); ++i) {
    if (req.laps[i].plan != tag) continue;
    ++s.laps;
    s.map_race_time_s += req.laps[i].map_lap_time_s;
    const PostEvalResult& r = res.laps[i];
    if (!r.ok()) {
      ++s.failed;
      continue;
    }
    solver += r.lap_time_s;
    ++measured;
    sum_error += r.error_s;
    sum_sq += r.error_s * r.error_s;
    s.max_abs_error_s = std::max(s.max_abs_error_s, std::abs(r.error_s));
  }
  if (measured > 0) {
    s.mean_error_s = sum_error / static_cast<double>(measured);
    s.rms_error_s = std::sqrt(sum_sq / static_cast<double>(measured));
  }
  if (s.failed == 0 && s.laps > 0) {
    s.race_time_s = solver;
    s.race_time_error_s = s.map_race_time_s - solver;
  }
  return s;
}

json post_evaluation_json(const PostEvalRequest& req, const PostEvaluation& res, std::size_t tag) {
  const PostEvalSummary s = summarize_post_evaluation(req, res, tag);
  auto number = [](double x) { return std::isfinite(x) ? json(x) : json(); };
  json laps = json::array();
  for (std::size_t i = 0; i < req.laps.size(); ++i) {
    if (req.laps[i].plan != tag) continue;
    const PostEvalResult& r = res.laps[i];
    laps.push_back({{"lap", req.laps[i].lap},
                    {"kind", engine::lap_kind_name(req.laps[i].kind)},
                    {"status", r.status},
                    {"reason", r.reason},
                    {"solver_lap_time_s", number(r.lap_time_s)},
                    {"map_lap_time_s", number(req.laps[i].map_lap_time_s)},
                    {"error_s", number(r.error_s)},
                    {"iterations", r.iterations},
                    {"solve_time_s", r.solve_time_s}});
  }
  return {{"race_time_s", number(s.race_time_s)},
          {"map_race_time_s", s.map_race_time_s},
          {"race_time_error_s", number(s.race_time_error_s)},
          {"max_abs_error_s", s.max_abs_error_s},
          {"rms_error_s", s.rms_error_s},
          {"mean_error_s", s.mean_error_s},
          {"failed", s.failed},
          {"laps", laps}};
}

}  // namespace pitwall::api
