#pragma once
// Durable jobs (map builds, plan post-evaluations, batches, car fits): recorded in the database
// before the request that creates them is answered, run by `threads` job threads, each job's solver
// work going through the compute queue like any request. At startup, jobs left queued or
// running by a server that died (SIGKILL included) are queued again; a map build then resumes
// from the points its build database already holds (api/map_build.hpp). On shutdown a running
// job is stopped and left queued (checkpointed), to resume at the next start; a cancelled job
// has its solver stopped and ends "cancelled".
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/context.hpp"

namespace pitwall::server {

class JobRunner {
 public:
  JobRunner(Context& ctx, std::size_t threads);
  ~JobRunner();

  void start();  // re-queues unfinished jobs, starts the threads
  void stop();   // checkpoints running jobs and joins

  // Records a queued job (committed) and schedules it; returns its id.
  std::string create(const std::string& kind, const std::string& object_id,
                     const nlohmann::json& request);
  // false when the job is already finished (or unknown).
  bool cancel(const std::string& id);

  // Where a map's build database is kept.
  std::string build_db_path(const std::string& map_id) const;

 private:
  void loop();
  void run(const storage::JobRecord& job);
  nlohmann::json run_map_build(const storage::JobRecord& job, const std::function<bool()>& stop);
  // A map build with "adaptive": the use case in a worker process, which solves its points in
  // worker processes of its own and stores them in the build database kept here.
  nlohmann::json run_adaptive_map_build(const storage::JobRecord& job,
                                        const std::function<bool()>& stop);
  nlohmann::json run_post_evaluation(const storage::JobRecord& job,
                                     const std::function<bool()>& stop);
  nlohmann::json run_batch(const storage::JobRecord& job, const std::function<bool()>& stop);
  // Runs `use_case` on `body` in a worker process of its own, holding one compute slot; its
  // progress lines go to on_progress; `task_fields` are added to the worker's task (what the
  // server decides, never the body: a build database's path). The report's document, or
  // HttpError (the use case's error; a worker that ended: "<what> failed"), or Stopped when
  // cancelled or shut down.
  nlohmann::json run_worker_use_case(const storage::JobRecord& job, const std::string& use_case,
                                     const nlohmann::json& body, const std::string& what,
                                     const std::function<void(const nlohmann::json&)>& on_progress,
                                     const std::function<bool()>& stop,
                                     const nlohmann::json& task_fields = nlohmann::json::object());
  nlohmann::json run_car_fit(const storage::JobRecord& job, const std::function<bool()>& stop);
  nlohmann::json run_race_direct(const storage::JobRecord& job, const std::function<bool()>& stop);
  bool cancel_requested(const std::string& id);
  // A job that ends without a result: its map, plan or car fit object becomes failed (batches
  // have none).
  void fail_object(const storage::JobRecord& job, const nlohmann::json& error);

  Context& ctx_;
  std::size_t thread_count_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::string> queue_;
  std::set<std::string> cancelled_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace pitwall::server
