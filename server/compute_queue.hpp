#pragma once
// The bounded compute queue: the one way solver work leaves the HTTP threads. Each of N
// executor threads owns one `pitwall worker` process (api/worker_pool.hpp), because Debian's
// Ipopt 3.11.9 + MUMPS is not thread-safe and must never run twice in one process; the server
// process itself never calls Ipopt. Synchronous requests submit a task and wait for it with a
// deadline; durable jobs submit theirs and wait without one (but can be cancelled). A task whose
// deadline passes or that is cancelled has its worker killed and replaced, so the solver stops.
// When `capacity` tasks are already waiting, submit() refuses (the caller answers 503 with
// Retry-After) instead of letting the queue grow without bound.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/metrics.hpp"

namespace pitwall::server {

struct ComputeOutcome {
  enum class Kind { kResult, kError, kFailure, kTimeout, kCancelled };
  Kind kind = Kind::kFailure;
  nlohmann::json message;  // the worker's final line ({"type": "result" | "error", ...})
  std::string reason;      // kFailure: why the worker ended (crash, bad output)
  double seconds = 0.0;    // wall time in the executor
};

// Work that manages its own worker processes (a map build: api/map_build.hpp's
// build_map_points) runs as a function on the executor thread, holding its slot; `stop` turns
// true on cancel, deadline or shutdown.
using ComputeFunction = std::function<ComputeOutcome(const std::function<bool()>& stop)>;

struct ComputeTask {
  std::string line;  // a worker-protocol task (one JSON object), or
  ComputeFunction function;
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
};

class ComputeQueue {
 public:
  struct Ticket;
  using TicketPtr = std::shared_ptr<Ticket>;

  ComputeQueue(std::vector<std::string> worker_argv, std::size_t workers, std::size_t capacity,
               Metrics& metrics);
  ~ComputeQueue();
  ComputeQueue(const ComputeQueue&) = delete;
  ComputeQueue& operator=(const ComputeQueue&) = delete;

  TicketPtr submit(ComputeTask task);  // nullptr when the queue is full or shut down
  ComputeOutcome wait(const TicketPtr& ticket);
  // Waits at most `timeout`; false if the task has not ended yet.
  bool wait_for(const TicketPtr& ticket, std::chrono::milliseconds timeout, ComputeOutcome& out);
  void cancel(const TicketPtr& ticket);
  // Stops taking tasks, cancels the running ones (their workers are killed) and joins.
  void shutdown();

  std::size_t depth() const;  // waiting
  std::size_t running() const;
  std::size_t capacity() const { return capacity_; }
  std::size_t workers() const { return threads_.size(); }
  bool accepting() const;

 private:
  void executor_loop();

  std::vector<std::string> worker_argv_;
  std::size_t capacity_;
  Metrics& metrics_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<TicketPtr> waiting_;
  std::size_t running_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace pitwall::server
