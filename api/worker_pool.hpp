#pragma once
// Solver worker processes. Debian's Ipopt 3.11.9 with MUMPS is not thread-safe, so every solve
// that must run beside another one (map builds, post-evaluation, the server) runs in a child
// process: `pitwall worker`, which reads one JSON task per line on stdin and answers with JSON
// lines on stdout (api/worker_protocol.hpp). This pool starts the children, hands each idle one
// the next task, streams their answers back to the caller's thread, and replaces a child that
// crashes or overruns its time limit, so one bad task never takes the others down.
#include <sys/types.h>
#include <chrono>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "engine/model/limits.hpp"

namespace pitwall::api {

// How many worker processes a front end may ask for (`--jobs`; not asked: available_cpus()).
inline constexpr engine::FieldLimit kWorkerCountLimit{
    "jobs", "1",
    1.0,    256.0,
    true,   true,
    false,  "worker processes, each an Ipopt solve at a time; more than the cores only queue"};

struct WorkerPoolOptions {
  std::vector<std::string> argv;  // the worker command, e.g. {"/path/pitwall", "worker"}
  std::size_t workers = 1;
  // Wall-clock limit per task; a worker that overruns it is killed and the task reported as
  // failed. Ipopt only has a CPU-time limit, so this is the wall-time guard.
  std::chrono::milliseconds task_timeout{std::chrono::minutes(10)};
  // Each worker leads a process group of its own, and every kill is sent to the whole group,
  // so workers that a worker started (post-evaluation, map builds in a worker) die with it.
  // The server's pools set this; a pool inside a worker leaves it off (its children stay in
  // the worker's group, which the outer pool kills), and so does the CLI (Ctrl-C reaches
  // the workers through the terminal's foreground group).
  bool own_process_group = false;
};

// One line a worker wrote for a task. `final` is true for the line that ends the task (its
// "type" is "result" or "error"); earlier lines are partial results or progress.
struct WorkerLine {
  std::size_t task = 0;  // index into the task list passed to run()
  std::string json;      // the line as written (one JSON object)
  bool final = false;
};

// A task the pool itself had to end: the worker died, overran the time limit, or wrote
// something that is not a protocol line. Reported instead of a final line.
struct WorkerFailure {
  std::size_t task = 0;
  std::string reason;  // e.g. "worker killed by signal 11 (SIGSEGV)", "timed out after 600 s"
};

class WorkerPool {
 public:
  explicit WorkerPool(WorkerPoolOptions options);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Runs every task (one JSON object each, no newlines) and returns when all have ended or
  // `cancelled()` returns true (then running workers are killed and replaced). Callbacks run on
  // the calling thread, in the order lines arrive.
  void run(
      const std::vector<std::string>& tasks, const std::function<void(const WorkerLine&)>& on_line,
      const std::function<void(const WorkerFailure&)>& on_failure,
      const std::function<bool()>& cancelled = [] { return false; });

  std::size_t size() const { return workers_.size(); }

 private:
  struct Worker {
    pid_t pid = -1;
    int to_child = -1;
    int from_child = -1;
    std::string buffer;  // bytes read but not yet a full line
    long task = -1;      // running task index, -1 when idle
    std::chrono::steady_clock::time_point started;
  };
  void start(Worker& w);
  void stop(Worker& w, bool kill_now);
  void kill_worker(const Worker& w) const;  // SIGKILL, to the group when it is the worker's
  bool send(Worker& w, const std::string& line);

  WorkerPoolOptions options_;
  std::vector<Worker> workers_;
};

}  // namespace pitwall::api
