#include "server/sync_compute.hpp"

#include <thread>

#include "api/lap_use_case.hpp"
#include "api/race_use_cases.hpp"
#include "server/http_util.hpp"
#include "server/problem.hpp"

namespace pitwall::server {

using nlohmann::json;

namespace {

Problem overloaded(const Context& ctx) {
  auto p = make_problem(503, "overloaded", "The server is busy",
                        "the compute queue is full (" + std::to_string(ctx.compute.capacity()) +
                            " waiting); retry after the Retry-After seconds");
  p.retry_after_s = ctx.config.retry_after_s;
  return p;
}

}  // namespace

json run_use_case(Context& ctx, const UseCaseCall& call) {
  ComputeTask task;
  task.line = json{{"kind", "use_case"},
                   {"use_case", call.use_case},
                   {"body", call.body},
                   {"workers", call.workers}}
                  .dump();
  if (call.time_limit_s > 0) {
    task.deadline = std::chrono::steady_clock::now() +
                    std::chrono::milliseconds(static_cast<long>(call.time_limit_s * 1000.0));
  }
  ComputeQueue::TicketPtr ticket;
  while (!(ticket = ctx.compute.submit(task))) {
    if (!call.wait_for_room || !ctx.accepting) {
      ctx.metrics.count_rejected("queue_full");
      throw HttpError(overloaded(ctx));
    }
    if (call.cancelled && call.cancelled()) fail(409, "cancelled", "Cancelled", "cancelled");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ComputeOutcome out;
  if (call.cancelled) {
    while (!ctx.compute.wait_for(ticket, std::chrono::milliseconds(200), out)) {
      if (call.cancelled()) ctx.compute.cancel(ticket);
    }
  } else {
    out = ctx.compute.wait(ticket);
  }
  using K = ComputeOutcome::Kind;
  switch (out.kind) {
    case K::kResult:
      return out.message.value("document", json());
    case K::kError: {
      auto p = problem_from_worker_error(out.message);
      if (p.status >= 500) {
        ctx.log({{"level", "error"},
                 {"request_id", request_state().request_id},
                 {"use_case", call.use_case},
                 {"error", out.message.value("message", std::string())}});
      }
      throw HttpError(p);
    }
    case K::kTimeout:
      fail(504, "timeout", "Time limit exceeded",
           "the " + call.use_case + " did not finish within " +
               std::to_string(static_cast<int>(call.time_limit_s)) + " s; its solver was stopped");
    case K::kCancelled: {
      auto p = make_problem(call.cancelled && call.cancelled() ? 409 : 503,
                            call.cancelled && call.cancelled() ? "cancelled" : "overloaded",
                            "The computation was cancelled", out.reason);
      p.retry_after_s = ctx.config.retry_after_s;
      throw HttpError(p);
    }
    case K::kFailure:
      break;
  }
  fail(422, "solver-failed", "The solver failed", "the solver worker ended: " + out.reason);
}

void require_solved(const std::string& use_case, const json& document) {
  api::Report r;
  r.document = document;
  const auto failure = use_case == "lap" ? api::lap_failure(r) : api::race_failure(r);
  if (!failure.empty()) fail(422, "solver-failed", "The solver did not find a solution", failure);
}

}  // namespace pitwall::server
