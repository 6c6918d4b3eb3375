#include "server/context.hpp"

#include "api/cpu_budget.hpp"
#include "api/data_dir.hpp"
#include "server/job_runner.hpp"
#include "server/objects.hpp"

namespace pitwall::server {

namespace {
std::filesystem::path files_dir_of(const ServerConfig& c) {
  auto dir = c.files_dir.empty() ? std::filesystem::path(c.db_path + ".files")
                                 : std::filesystem::path(c.files_dir);
  std::filesystem::create_directories(dir);
  return dir;
}
std::size_t worker_count(const ServerConfig& c) {
  return c.workers ? c.workers : api::available_cpus();
}
}  // namespace

Context::Context(const ServerConfig& c)
    : config(c),
      access(access_policy(c)),  // first: a bad name stops the start before anything opens
      files_dir(files_dir_of(c)),
      store(c.db_path, c.storage_busy_timeout_ms),
      responses(c.response_cache_bytes),
      compute(c.worker_argv, worker_count(c), c.queue_limit, metrics),
      jobs(std::make_unique<JobRunner>(*this, c.job_threads)) {
  store.set_object_listener(
      [this](const std::string& kind, const std::string& id) { responses.invalidate(kind, id); });
  // Paths under these never reach a client (objects.hpp's public_document).
  add_private_root(files_dir);
  try {
    add_private_root(api::cache_dir());
    add_private_root(api::data_dir());
  } catch (const std::exception&) {
    // No cache or data folder: nothing of theirs can be in a document either.
  }
}

Context::~Context() {
  jobs->stop();
  compute.shutdown();
}

void Context::log(const nlohmann::json& line) {
  if (config.log == nullptr) return;
  nlohmann::json l = line;
  const auto now = std::chrono::system_clock::now();
  l["ts"] = std::chrono::duration<double>(now.time_since_epoch()).count();
  std::lock_guard lock(log_mutex);
  *config.log << l.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n'
              << std::flush;
}

Metrics::Gauges Context::gauges() {
  Metrics::Gauges g;
  g.jobs_by_state = store.job_counts_by_state();
  g.queue_depth = compute.depth();
  g.queue_running = compute.running();
  g.queue_capacity = compute.capacity();
  g.workers = compute.workers();
  const auto cache = responses.stats();
  g.response_cache_hits = cache.hits;
  g.response_cache_misses = cache.misses;
  g.response_cache_evictions = cache.evictions;
  g.response_cache_entries = cache.entries;
  g.response_cache_bytes = cache.bytes;
  return g;
}

}  // namespace pitwall::server
