#pragma once
// What every route handler and the job runner share: configuration, the database, the compute
// queue, metrics, the cache of answers and the folder of stored files.
#include <atomic>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>

#include "server/compute_queue.hpp"
#include "server/config.hpp"
#include "server/metrics.hpp"
#include "server/request_policy.hpp"
#include "server/response_cache.hpp"
#include "storage/service_store.hpp"

namespace pitwall::server {

class JobRunner;

struct Context {
  ServerConfig config;
  AccessPolicy access;  // Host allowlist and CORS origins (request_policy.hpp)
  RouteTable routes;    // every route's methods, as add_route registers them
  std::filesystem::path files_dir;
  storage::ServiceStore store;
  ResponseCache responses;  // answers of stored objects; the store drops those it changes
  Metrics metrics;
  ComputeQueue compute;
  std::unique_ptr<JobRunner> jobs;
  std::atomic<bool> accepting{true};  // false while shutting down
  std::mutex log_mutex;

  explicit Context(const ServerConfig& c);
  ~Context();
  void log(const nlohmann::json& line);  // one JSON object per line, when config.log is set
  Metrics::Gauges gauges();
};

}  // namespace pitwall::server
