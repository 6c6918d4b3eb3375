#include "server/compute_queue.hpp"

#include "api/worker_pool.hpp"

namespace pitwall::server {

struct ComputeQueue::Ticket {
  ComputeTask task;
  std::atomic<bool> cancelled{false};
  std::mutex mutex;
  std::condition_variable cv;
  bool done = false;
  ComputeOutcome outcome;
};

namespace {

void finish(ComputeQueue::Ticket& t, ComputeOutcome outcome) {
  std::lock_guard lock(t.mutex);
  t.outcome = std::move(outcome);
  t.done = true;
  t.cv.notify_all();
}

}  // namespace

ComputeQueue::ComputeQueue(std::vector<std::string> worker_argv, std::size_t workers,
                           std::size_t capacity, Metrics& metrics)
    : worker_argv_(std::move(worker_argv)), capacity_(capacity), metrics_(metrics) {
  for (std::size_t i = 0; i < std::max<std::size_t>(workers, 1); ++i) {
    threads_.emplace_back([this] { executor_loop(); });
  }
}

ComputeQueue::~ComputeQueue() {
  shutdown();
}

ComputeQueue::TicketPtr ComputeQueue::submit(ComputeTask task) {
  auto ticket = std::make_shared<Ticket>();
  ticket->task = std::move(task);
  {
    std::lock_guard lock(mutex_);
    if (stopping_ || waiting_.size() >= capacity_) return nullptr;
    waiting_.push_back(ticket);
  }
  wake_.notify_one();
  return ticket;
}

ComputeOutcome ComputeQueue::wait(const TicketPtr& t) {
  std::unique_lock lock(t->mutex);
  t->cv.wait(lock, [&] { return t->done; });
  return t->outcome;
}

bool ComputeQueue::wait_for(const TicketPtr& t, std::chrono::milliseconds timeout,
                            ComputeOutcome& out) {
  std::unique_lock lock(t->mutex);
  if (!t->cv.wait_for(lock, timeout, [&] { return t->done; })) return false;
  out = t->outcome;
  return true;
}

void ComputeQueue::cancel(const TicketPtr& t) {
  t->cancelled = true;
  // A task still waiting ends at once; a running one is stopped by its executor.
  bool removed = false;
  {
    std::lock_guard lock(mutex_);
    for (auto it = waiting_.begin(); it != waiting_.end(); ++it) {
      if (*it == t) {
        waiting_.erase(it);
        removed = true;
        break;
      }
    }
  }
  if (removed) {
    ComputeOutcome o;
    o.kind = ComputeOutcome::Kind::kCancelled;
    finish(*t, o);
  }
}

void ComputeQueue::shutdown() {
  std::deque<TicketPtr> left;
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
    left.swap(waiting_);
  }
  wake_.notify_all();
  for (auto& t : left) {
    ComputeOutcome o;
    o.kind = ComputeOutcome::Kind::kCancelled;
    o.reason = "the server is shutting down";
    finish(*t, o);
  }
  for (auto& th : threads_) {
    if (th.joinable()) th.join();
  }
  threads_.clear();
}

std::size_t ComputeQueue::depth() const {
  std::lock_guard lock(mutex_);
  return waiting_.size();
}

std::size_t ComputeQueue::running() const {
  std::lock_guard lock(mutex_);
  return running_;
}

bool ComputeQueue::accepting() const {
  std::lock_guard lock(mutex_);
  return !stopping_ && waiting_.size() < capacity_;
}

void ComputeQueue::executor_loop() {
  std::unique_ptr<api::WorkerPool> pool;  // started on first use, replaced by itself on crash
  while (true) {
    TicketPtr t;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !waiting_.empty(); });
      if (stopping_) return;
      t = waiting_.front();
      waiting_.pop_front();
      ++running_;
    }
    const auto started = std::chrono::steady_clock::now();
    auto stop = [&] {
      if (t->cancelled) return true;
      if (std::chrono::steady_clock::now() > t->task.deadline) return true;
      std::lock_guard lock(mutex_);
      return stopping_;
    };
    ComputeOutcome out;
    try {
      if (t->task.function) {
        out = t->task.function(stop);
      } else {
        if (!pool) {
          api::WorkerPoolOptions options;
          options.argv = worker_argv_;
          options.workers = 1;
          // Deadlines are the tickets' own (stop above); this is only the last resort.
          options.task_timeout = std::chrono::hours(24);
          // A worker may start workers of its own (post-evaluation): a cancel, a time limit
          // or shutdown must end them too, so each worker leads a process group.
          options.own_process_group = true;
          pool = std::make_unique<api::WorkerPool>(options);
        }
        bool ended = false;
        pool->run(
            {t->task.line},
            [&](const api::WorkerLine& line) {
              if (!line.final) return;
              ended = true;
              out.message = nlohmann::json::parse(line.json, nullptr, false);
              out.kind = out.message.value("type", "") == "result" ? ComputeOutcome::Kind::kResult
                                                                   : ComputeOutcome::Kind::kError;
            },
            [&](const api::WorkerFailure& f) {
              ended = true;
              out.kind = ComputeOutcome::Kind::kFailure;
              out.reason = f.reason;
            },
            stop);
        if (!ended) {
          out.kind = ComputeOutcome::Kind::kCancelled;
          out.reason = "cancelled";
        }
      }
    } catch (const std::exception& e) {
      out.kind = ComputeOutcome::Kind::kFailure;
      out.reason = e.what();
    }
    if (out.kind == ComputeOutcome::Kind::kCancelled && !t->cancelled &&
        std::chrono::steady_clock::now() > t->task.deadline) {
      out.kind = ComputeOutcome::Kind::kTimeout;
      out.reason = "the time limit passed; the solver was stopped";
    }
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    metrics_.add_solver_seconds(out.seconds);
    {
      std::lock_guard lock(mutex_);
      --running_;
    }
    finish(*t, out);
  }
}

}  // namespace pitwall::server
