#include "server/job_runner.hpp"

#include <algorithm>
#include <filesystem>

#include "api/car_fit_use_case.hpp"
#include "api/map_build.hpp"
#include "api/map_use_cases.hpp"
#include "api/race_direct_use_case.hpp"
#include "api/service_requests.hpp"
#include "api/worker_pool.hpp"
#include "engine/ident/car_fit.hpp"
#include "server/http_util.hpp"
#include "server/objects.hpp"
#include "server/problem.hpp"
#include "server/sync_compute.hpp"

namespace pitwall::server {

using nlohmann::json;

namespace {

// Thrown inside a job when it was stopped (cancel or shutdown) before it finished.
struct Stopped {};

// Durable jobs wait for a compute slot without a deadline (the queue may be full of
// synchronous work) and cancel their task when the job is stopped.
ComputeOutcome run_in_compute_slot(ComputeQueue& compute, ComputeTask task,
                                   const std::function<bool()>& stop) {
  ComputeQueue::TicketPtr ticket;
  while (!(ticket = compute.submit(task))) {
    if (stop()) throw Stopped{};
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ComputeOutcome out;
  while (!compute.wait_for(ticket, std::chrono::milliseconds(200), out)) {
    if (stop()) compute.cancel(ticket);
  }
  return out;
}

}  // namespace

JobRunner::JobRunner(Context& ctx, std::size_t threads)
    : ctx_(ctx), thread_count_(std::max<std::size_t>(threads, 1)) {}

JobRunner::~JobRunner() {
  stop();
}

std::string JobRunner::build_db_path(const std::string& map_id) const {
  const auto dir = ctx_.files_dir / "builds";
  std::filesystem::create_directories(dir);
  return (dir / (map_id.substr(0, 16) + ".db")).string();
}

void JobRunner::start() {
  for (const auto& j : ctx_.store.unfinished_jobs()) {
    if (j.state == "running") ctx_.store.set_job_state(j.id, "queued");
    ctx_.log({{"level", "info"}, {"event", "job_requeued"}, {"job_id", j.id}, {"kind", j.kind}});
    std::lock_guard lock(mutex_);
    queue_.push_back(j.id);
  }
  for (std::size_t i = 0; i < thread_count_; ++i) threads_.emplace_back([this] { loop(); });
}

void JobRunner::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
  threads_.clear();
}

std::string JobRunner::create(const std::string& kind, const std::string& object_id,
                              const json& request) {
  storage::JobRecord j;
  j.id = random_id();
  j.kind = kind;
  j.object_id = object_id;
  j.request_json = request.dump();
  ctx_.store.insert_job(j);
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(j.id);
  }
  wake_.notify_one();
  return j.id;
}

bool JobRunner::cancel(const std::string& id) {
  const auto job = ctx_.store.find_job(id);
  if (!job || job_finished(job->state)) return false;
  {
    std::lock_guard lock(mutex_);
    cancelled_.insert(id);
  }
  // A queued job ends at once (its object first, so that whoever sees the job cancelled sees
  // the object failed); a running one when its solver has been stopped.
  if (job->state == "queued") {
    fail_object(*job, json());
    ctx_.store.set_job_state(id, "cancelled");
  }
  return true;
}

void JobRunner::fail_object(const storage::JobRecord& job, const json& error) {
  if (job.kind == "batch") return;
  const std::string kind = job.kind == "map_build"     ? "map"
                           : job.kind == "car_fit"     ? "car_fit"
                           : job.kind == "race_direct" ? "race_direct"
                                                       : "plan";
  json result{{"job_id", job.id}, {"error", error}};
  // A car fit that did not converge left its report beside the error: keep it.
  if (const auto o = ctx_.store.find_object(kind, job.object_id); o && kind == "car_fit") {
    const auto before = json::parse(o->result_json, nullptr, false);
    if (before.is_object() && before.contains("report")) result["report"] = before["report"];
  }
  ctx_.store.update_object(kind, job.object_id, "failed", result.dump());
}

bool JobRunner::cancel_requested(const std::string& id) {
  std::lock_guard lock(mutex_);
  return cancelled_.count(id) > 0;
}

void JobRunner::loop() {
  while (true) {
    std::string id;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      id = queue_.front();
      queue_.pop_front();
    }
    try {
      const auto job = ctx_.store.find_job(id);
      if (!job || job_finished(job->state)) continue;
      run(*job);
    } catch (const std::exception& e) {
      // The database refused the job's own bookkeeping (its state, its object): the row
      // stays queued or running and is taken up again at the next start; this thread goes on.
      ctx_.log({{"level", "error"},
                {"event", "job_storage_failed"},
                {"job_id", id},
                {"error", e.what()}});
    }
  }
}

void JobRunner::run(const storage::JobRecord& job) {
  auto stop = [&] {
    std::lock_guard lock(mutex_);
    return stopping_ || cancelled_.count(job.id) > 0;
  };
  if (!ctx_.store.set_job_state(job.id, "running")) return;
  ctx_.log({{"level", "info"}, {"event", "job_started"}, {"job_id", job.id}, {"kind", job.kind}});
  json error;
  json result_url;
  try {
    if (job.kind == "map_build") {
      result_url = run_map_build(job, stop);
    } else if (job.kind == "post_evaluation") {
      result_url = run_post_evaluation(job, stop);
    } else if (job.kind == "car_fit") {
      result_url = run_car_fit(job, stop);
    } else if (job.kind == "race_direct") {
      result_url = run_race_direct(job, stop);
    } else {
      result_url = run_batch(job, stop);
    }
  } catch (const Stopped&) {
  } catch (const HttpError& e) {
    error = e.problem().to_json();
  } catch (const engine::InputError& e) {
    error = problem_from_input_error(e, 422).to_json();
  } catch (const std::exception& e) {
    // The text may name the server's files (a database, a build folder): logged, not shown.
    ctx_.log({{"level", "error"}, {"event", "job_error"}, {"job_id", job.id}, {"error", e.what()}});
    error = make_problem(500, "internal-error", "The job failed",
                         "an unexpected error was logged with the job id")
                .to_json();
  }
  // A job that ends without a result marks its object failed before the job's own state
  // changes: a client that sees the job cancelled or failed sees the object failed too.
  if (cancel_requested(job.id)) {
    fail_object(job, error);
    ctx_.store.set_job_state(job.id, "cancelled");
  } else if (stop()) {
    // Shutdown: checkpointed, resumes at the next start.
    ctx_.store.set_job_state(job.id, "queued");
  } else if (!error.is_null()) {
    fail_object(job, error);
    ctx_.store.set_job_state(job.id, "failed", error.dump());
  } else {
    ctx_.store.set_job_state(job.id, "succeeded", "null", result_url.get<std::string>());
  }
  ctx_.log({{"level", "info"},
            {"event", "job_ended"},
            {"job_id", job.id},
            {"state", ctx_.store.find_job(job.id)->state}});
}

json JobRunner::run_map_build(const storage::JobRecord& job, const std::function<bool()>& stop) {
  const auto request = json::parse(job.request_json);
  if (request.contains("adaptive")) return run_adaptive_map_build(job, stop);
  const auto inputs = api::map_inputs_from_json(request.at("inputs"), "request body");
  const auto db = build_db_path(job.object_id);
  json build, fit, shown;
  ComputeTask task;
  task.function = [&](const std::function<bool()>& slot_stop) {
    auto stopped = [&] { return stop() || slot_stop(); };
    api::MapBuildRequest r;
    r.inputs = inputs;
    r.jobs = 1;  // one worker process per compute slot
    r.db_path = db;
    r.worker_command = ctx_.config.worker_argv;
    const auto report = api::build_map_points(
        r,
        [&](const api::MapBuildProgress& p) {
          const auto have = static_cast<std::int64_t>(p.stored + p.done);
          const auto total = static_cast<std::int64_t>(p.total);
          ctx_.store.update_job_progress(
              job.id, have, total,
              total > 0 ? 100.0 * static_cast<double>(have) / static_cast<double>(total) : 0.0,
              p.points_per_s > 0 ? std::optional<double>(p.eta_s) : std::nullopt);
        },
        stopped);
    build = report.document;
    ComputeOutcome out;
    if (stopped() || !build.value("complete", false)) {
      out.kind = ComputeOutcome::Kind::kCancelled;
      return out;
    }
    api::MapFitRequest f;
    f.inputs = inputs;
    f.db_path = db;
    fit = api::fit_map(f).document;
    if (auto m = api::find_map(job.object_id)) shown = api::show_map(*m).document;
    out.kind = ComputeOutcome::Kind::kResult;
    return out;
  };
  ComputeOutcome out = run_in_compute_slot(ctx_.compute, task, stop);
  if (out.kind == ComputeOutcome::Kind::kFailure) {
    fail(500, "internal-error", "The map build failed", out.reason);
  }
  if (out.kind != ComputeOutcome::Kind::kResult) throw Stopped{};
  ctx_.store.update_object("map", job.object_id, "ready",
                           json{{"job_id", job.id},
                                {"build", build},
                                {"fit", fit},
                                {"map", shown},
                                {"download_url", "/v1/maps/" + job.object_id + "/download"}}
                               .dump());
  return "/v1/maps/" + job.object_id;
}

json JobRunner::run_adaptive_map_build(const storage::JobRecord& job,
                                       const std::function<bool()>& stop) {
  const auto request = json::parse(job.request_json);
  json body = request.at("inputs");
  body["adaptive"] = request.at("adaptive");
  // Progress: while sampling, the points chosen against the solve budget (the target may stop
  // it sooner); then the validation grid's points against its size. The detail is the last
  // progress line (its phase, round, estimated rmse, ...).
  const std::int64_t budget = request["adaptive"].value("max_solves", std::int64_t{1});
  ctx_.store.update_job_progress(job.id, 0, budget, 0.0, std::nullopt);
  const json document = run_worker_use_case(
      job, "map_build_adaptive", body, "The adaptive map build",
      [&](const json& m) {
        json progress = m;
        progress.erase("type");
        const bool validation = m.value("phase", "") == "validation";
        const std::int64_t total =
            std::max<std::int64_t>(1, validation ? m.value("total", std::int64_t{1}) : budget);
        const std::int64_t done = std::clamp<std::int64_t>(
            m.value(validation ? "points" : "solves", std::int64_t{0}), 0, total);
        const json eta = m.value("eta_s", json());
        ctx_.store.update_job_progress(
            job.id, done, total, 100.0 * static_cast<double>(done) / static_cast<double>(total),
            eta.is_number() ? std::optional<double>(eta.get<double>()) : std::nullopt,
            progress.dump());
        ctx_.store.update_object("map", job.object_id, "pending",
                                 json{{"job_id", job.id}, {"progress", progress}}.dump());
      },
      stop, {{"db_path", build_db_path(job.object_id)}, {"workers", 1}});
  json shown;
  if (auto m = api::find_map(job.object_id)) shown = api::show_map(*m).document;
  if (shown.is_null())
    fail(500, "internal-error", "The adaptive map build failed", "no map was written");
  const auto done = document.value("solves_used", std::int64_t{0});
  ctx_.store.update_job_progress(job.id, done, std::max<std::int64_t>(done, 1), 100.0,
                                 std::nullopt);
  ctx_.store.update_object("map", job.object_id, "ready",
                           json{{"job_id", job.id},
                                {"build", document},
                                {"map", shown},
                                {"download_url", "/v1/maps/" + job.object_id + "/download"}}
                               .dump());
  return "/v1/maps/" + job.object_id;
}

json JobRunner::run_post_evaluation(const storage::JobRecord& job,
                                    const std::function<bool()>& stop) {
  const auto request = json::parse(job.request_json);
  UseCaseCall call;
  call.use_case = "plan";
  call.body = request.at("body");
  call.time_limit_s = 0;
  call.workers = std::max<std::size_t>(1, ctx_.compute.workers());
  call.cancelled = stop;
  call.wait_for_room = true;
  ctx_.store.update_job_progress(job.id, 0, 1, 0.0, std::nullopt);
  const auto doc = run_use_case(ctx_, call);
  if (stop()) throw Stopped{};
  require_solved("plan", doc);
  ctx_.store.update_object("plan", job.object_id, "ready", doc.dump());
  ctx_.store.update_job_progress(job.id, 1, 1, 100.0, std::nullopt);
  return "/v1/plans/" + job.object_id;
}

json JobRunner::run_batch(const storage::JobRecord& job, const std::function<bool()>& stop) {
  const auto request = json::parse(job.request_json);
  const auto& items = request.at("items");
  const auto total = static_cast<std::int64_t>(items.size());
  std::int64_t done = 0;
  for (const auto& item : ctx_.store.children("batch_items", job.object_id)) {
    if (item.state != "queued") ++done;
  }
  for (const auto& item : ctx_.store.children("batch_items", job.object_id)) {
    if (item.state != "queued") continue;
    if (stop()) throw Stopped{};
    storage::ChildRecord c = item;
    const auto kind = item.kind;
    const auto body = json::parse(item.request_json);
    const auto hash = inputs_hash_of(kind, body);
    try {
      auto existing = ctx_.store.find_object_by_hash(kind, hash);
      if (!existing || existing->status != "ready") {
        UseCaseCall call;
        call.use_case = kind;
        call.body = body;
        call.time_limit_s = ctx_.config.sync_time_limit_s;
        call.cancelled = stop;
        call.wait_for_room = true;
        const auto doc = run_use_case(ctx_, call);
        require_solved(kind, doc);
        storage::ObjectRecord o;
        o.id = hash;
        o.kind = kind;
        o.inputs_hash = hash;
        o.request_json = body.dump();
        o.result_json = doc.dump();
        ctx_.store.insert_object(o);
      }
      c.state = "succeeded";
      c.object_id = hash;
    } catch (const HttpError& e) {
      if (stop()) throw Stopped{};
      c.state = "failed";
      c.error_json = e.problem().to_json().dump();
    }
    ctx_.store.put_child("batch_items", c);
    ++done;
    ctx_.store.update_job_progress(job.id, done, total,
                                   100.0 * static_cast<double>(done) / static_cast<double>(total),
                                   std::nullopt);
  }
  return "/v1/batches/" + job.object_id;
}

json JobRunner::run_worker_use_case(const storage::JobRecord& job, const std::string& use_case,
                                    const json& body, const std::string& what,
                                    const std::function<void(const json&)>& on_progress,
                                    const std::function<bool()>& stop, const json& task_fields) {
  json document;
  json worker_error;
  ComputeTask task;
  // The use case runs in a worker process of its own (Ipopt is not thread-safe, and the server
  // never solves), holding one compute slot; its progress lines go to on_progress as they come.
  task.function = [&](const std::function<bool()>& slot_stop) {
    auto stopped = [&] { return stop() || slot_stop(); };
    api::WorkerPoolOptions options;
    options.argv = ctx_.config.worker_argv;
    options.workers = 1;
    options.task_timeout = std::chrono::hours(24);  // stopped by cancel or shutdown, not a clock
    options.own_process_group = true;
    api::WorkerPool pool(options);
    ComputeOutcome out;
    out.kind = ComputeOutcome::Kind::kCancelled;
    json line_json = task_fields;
    line_json.update(json{{"kind", "use_case"}, {"use_case", use_case}, {"body", body}});
    const std::string line = line_json.dump();
    pool.run(
        {line},
        [&](const api::WorkerLine& l) {
          const auto m = json::parse(l.json, nullptr, false);
          if (m.is_discarded()) return;
          if (!l.final) {
            if (m.value("type", "") == "progress") on_progress(m);
            return;
          }
          if (m.value("type", "") == "result") {
            document = m.value("document", json());
            out.kind = ComputeOutcome::Kind::kResult;
          } else {
            worker_error = m;
            out.kind = ComputeOutcome::Kind::kError;
          }
        },
        [&](const api::WorkerFailure& f) {
          out.kind = ComputeOutcome::Kind::kFailure;
          out.reason = f.reason;
        },
        stopped);
    return out;
  };
  ComputeOutcome out = run_in_compute_slot(ctx_.compute, task, stop);
  if (out.kind == ComputeOutcome::Kind::kError) {
    auto p = problem_from_worker_error(worker_error);
    if (p.status >= 500) {
      ctx_.log({{"level", "error"},
                {"event", use_case + "_failed"},
                {"job_id", job.id},
                {"error", worker_error.value("message", std::string())}});
    }
    throw HttpError(p);
  }
  if (out.kind == ComputeOutcome::Kind::kFailure)
    fail(422, "solver-failed", what + " failed", "the solver worker ended: " + out.reason);
  if (out.kind != ComputeOutcome::Kind::kResult) throw Stopped{};
  return document;
}

json JobRunner::run_car_fit(const storage::JobRecord& job, const std::function<bool()>& stop) {
  const auto request = json::parse(job.request_json);
  const json& body = request.at("body");
  // Progress: the iteration budgets of the refinement's stages (QSS; then, unless "nlp": false,
  // the lap NLP on the coarse line and its polish on the fine one; engine/ident/car_fit.hpp).
  const engine::ident::CarFitOptions fit_options;
  const std::int64_t per_stage = fit_options.max_iterations;
  const bool nlp = body.value("nlp", true);
  const std::int64_t total = per_stage + (nlp ? per_stage + fit_options.polish_iterations : 0);
  ctx_.store.update_job_progress(job.id, 0, total, 0.0, std::nullopt);
  const json document = run_worker_use_case(
      job, "car_fit", body, "The car fit",
      [&](const json& m) {
        const auto stage = m.value("stage", std::string());
        const std::int64_t before = stage == "nlp"        ? per_stage
                                    : stage == "nlp-fine" ? 2 * per_stage
                                                          : 0;
        const std::int64_t done = std::min(total, before + m.value("iteration", 0));
        const json progress = {{"stage", stage},
                               {"iteration", m.value("iteration", 0)},
                               {"cost", m.contains("cost") ? m["cost"] : json()}};
        ctx_.store.update_job_progress(
            job.id, done, total, 100.0 * static_cast<double>(done) / static_cast<double>(total),
            std::nullopt, progress.dump());
        ctx_.store.update_object("car_fit", job.object_id, "pending",
                                 json{{"job_id", job.id}, {"progress", progress}}.dump());
      },
      stop);
  api::Report report;
  report.document = document;
  if (const auto failure = api::car_fit_failure(report); !failure.empty()) {
    // Not converged: the job fails with the reason, and the object keeps the report (what the
    // fit reached, without a car) for whoever wants to see why.
    auto p = make_problem(422, "solver-failed", "The car fit did not converge", failure);
    ctx_.store.update_object(
        "car_fit", job.object_id, "failed",
        json{{"job_id", job.id}, {"error", p.to_json()}, {"report", document}}.dump());
    throw HttpError(p);
  }
  ctx_.store.update_job_progress(job.id, total, total, 100.0, std::nullopt);
  ctx_.store.update_object("car_fit", job.object_id, "ready", document.dump());
  return "/v1/cars/fits/" + job.object_id;
}

json JobRunner::run_race_direct(const storage::JobRecord& job, const std::function<bool()>& stop) {
  const auto request = json::parse(job.request_json);
  const json& body = request.at("body");
  // Progress: the outer iterations of the mass profile (engine/race_direct), each one solve of
  // the whole race; done counts the ended ones against the options' most, and the detail is the
  // last report (the Ipopt iterate of the solve running, or the end of an outer iteration).
  const std::int64_t total = engine::DirectRaceOptions{}.max_mass_iterations;
  ctx_.store.update_job_progress(job.id, 0, total, 0.0, std::nullopt);
  const json document = run_worker_use_case(
      job, "race_direct", body, "The full-race solve",
      [&](const json& m) {
        json progress = m;
        progress.erase("type");
        const int iteration = m.value("iteration", 0);
        const std::int64_t done = std::clamp<std::int64_t>(
            m.value("iteration_done", false) ? iteration : iteration - 1, 0, total);
        ctx_.store.update_job_progress(
            job.id, done, total, 100.0 * static_cast<double>(done) / static_cast<double>(total),
            std::nullopt, progress.dump());
        ctx_.store.update_object("race_direct", job.object_id, "pending",
                                 json{{"job_id", job.id}, {"progress", progress}}.dump());
      },
      stop);
  api::Report report;
  report.document = document;
  if (const auto failure = api::race_direct_failure(report); !failure.empty()) {
    auto p = make_problem(422, "solver-failed", "The full-race solve did not converge", failure);
    ctx_.store.update_object(
        "race_direct", job.object_id, "failed",
        json{{"job_id", job.id}, {"error", p.to_json()}, {"report", document}}.dump());
    throw HttpError(p);
  }
  ctx_.store.update_job_progress(job.id, total, total, 100.0, std::nullopt);
  ctx_.store.update_object("race_direct", job.object_id, "ready", document.dump());
  return "/v1/races/direct/" + job.object_id;
}

}  // namespace pitwall::server
