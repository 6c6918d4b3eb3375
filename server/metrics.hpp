#pragma once
// Prometheus metrics of the service (text exposition format 0.0.4): requests by route pattern
// and status, request latency histogram by route, solver seconds, plus gauges the renderer is
// handed (jobs by state, queue depth). Routes are the registered patterns, never raw paths,
// so a client cannot grow the label set.
#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <utility>

namespace pitwall::server {

class Metrics {
 public:
  void record_request(const std::string& route, int status, double seconds);
  void add_solver_seconds(double seconds);
  void count_rejected(const std::string& reason);  // queue full, limits

  struct Gauges {
    std::map<std::string, std::int64_t> jobs_by_state;
    std::size_t queue_depth = 0;
    std::size_t queue_running = 0;
    std::size_t queue_capacity = 0;
    std::size_t workers = 0;
    std::uint64_t response_cache_hits = 0;  // server/response_cache.hpp
    std::uint64_t response_cache_misses = 0;
    std::uint64_t response_cache_evictions = 0;
    std::size_t response_cache_entries = 0;
    std::size_t response_cache_bytes = 0;
  };
  std::string render(const Gauges& gauges);

 private:
  static constexpr std::array<double, 12> kBuckets = {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05,
                                                      0.1,   0.25,   0.5,   1.0,  5.0,   30.0};
  struct Histogram {
    std::array<std::uint64_t, kBuckets.size()> counts{};
    std::uint64_t count = 0;
    double sum = 0.0;
  };
  std::mutex mutex_;
  std::map<std::pair<std::string, int>, std::uint64_t> requests_;
  std::map<std::string, Histogram> latency_;
  std::map<std::string, std::uint64_t> rejected_;
  double solver_seconds_ = 0.0;
};

}  // namespace pitwall::server
