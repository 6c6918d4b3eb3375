#include "server/metrics.hpp"

#include <sstream>

namespace pitwall::server {
namespace {

// Label values: only our route patterns and reasons, but escape anyway (\, ", newline).
std::string label(const std::string& v) {
  std::string out;
  for (const char c : v) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}

}  // namespace

void Metrics::record_request(const std::string& route, int status, double seconds) {
  std::lock_guard lock(mutex_);
  ++requests_[{route, status}];
  auto& h = latency_[route];
  for (std::size_t i = 0; i < kBuckets.size(); ++i) {
    if (seconds <= kBuckets[i]) ++h.counts[i];
  }
  ++h.count;
  h.sum += seconds;
}

void Metrics::add_solver_seconds(double seconds) {
  std::lock_guard lock(mutex_);
  solver_seconds_ += seconds;
}

void Metrics::count_rejected(const std::string& reason) {
  std::lock_guard lock(mutex_);
  ++rejected_[reason];
}

std::string Metrics::render(const Gauges& g) {
  std::lock_guard lock(mutex_);
  std::ostringstream out;
  out << "# HELP pitwall_http_requests_total HTTP requests answered, by route pattern and status.\n"
         "# TYPE pitwall_http_requests_total counter\n";
  for (const auto& [key, n] : requests_) {
    out << "pitwall_http_requests_total{route=\"" << label(key.first) << "\",status=\""
        << key.second << "\"} " << n << "\n";
  }
  out << "# HELP pitwall_http_request_duration_seconds Time from request headers read to "
         "response written.\n# TYPE pitwall_http_request_duration_seconds histogram\n";
  for (const auto& [route, h] : latency_) {
    const auto r = label(route);
    for (std::size_t i = 0; i < kBuckets.size(); ++i) {
      out << "pitwall_http_request_duration_seconds_bucket{route=\"" << r << "\",le=\""
          << kBuckets[i] << "\"} " << h.counts[i] << "\n";
    }
    out << "pitwall_http_request_duration_seconds_bucket{route=\"" << r << "\",le=\"+Inf\"} "
        << h.count << "\n";
    out << "pitwall_http_request_duration_seconds_sum{route=\"" << r << "\"} " << h.sum << "\n";
    out << "pitwall_http_request_duration_seconds_count{route=\"" << r << "\"} " << h.count << "\n";
  }
  out << "# HELP pitwall_rejected_requests_total Requests refused before any work: limits, "
         "overload.\n# TYPE pitwall_rejected_requests_total counter\n";
  for (const auto& [reason, n] : rejected_) {
    out << "pitwall_rejected_requests_total{reason=\"" << label(reason) << "\"} " << n << "\n";
  }
  out << "# HELP pitwall_jobs Durable jobs by state.\n# TYPE pitwall_jobs gauge\n";
  for (const auto& [state, n] : g.jobs_by_state) {
    out << "pitwall_jobs{state=\"" << label(state) << "\"} " << n << "\n";
  }
  out << "# HELP pitwall_solver_seconds_total Wall time spent in solver worker tasks.\n"
         "# TYPE pitwall_solver_seconds_total counter\npitwall_solver_seconds_total "
      << solver_seconds_ << "\n";
  out << "# HELP pitwall_queue_depth Compute tasks waiting for a worker.\n"
         "# TYPE pitwall_queue_depth gauge\npitwall_queue_depth "
      << g.queue_depth << "\n";
  out << "# HELP pitwall_queue_running Compute tasks running in workers.\n"
         "# TYPE pitwall_queue_running gauge\npitwall_queue_running "
      << g.queue_running << "\n";
  out << "# HELP pitwall_queue_capacity Compute tasks that may wait before requests are refused.\n"
         "# TYPE pitwall_queue_capacity gauge\npitwall_queue_capacity "
      << g.queue_capacity << "\n";
  out << "# HELP pitwall_workers Solver worker processes.\n# TYPE pitwall_workers gauge\n"
         "pitwall_workers "
      << g.workers << "\n";
  out << "# HELP pitwall_response_cache_hits_total Stored plans and sweeps answered from memory.\n"
         "# TYPE pitwall_response_cache_hits_total counter\npitwall_response_cache_hits_total "
      << g.response_cache_hits << "\n";
  out << "# HELP pitwall_response_cache_misses_total Lookups of stored answers not in memory.\n"
         "# TYPE pitwall_response_cache_misses_total counter\npitwall_response_cache_misses_total "
      << g.response_cache_misses << "\n";
  out << "# HELP pitwall_response_cache_evictions_total Answers dropped to stay in the bound.\n"
         "# TYPE pitwall_response_cache_evictions_total counter\n"
         "pitwall_response_cache_evictions_total "
      << g.response_cache_evictions << "\n";
  out << "# HELP pitwall_response_cache_entries Answers kept in memory.\n"
         "# TYPE pitwall_response_cache_entries gauge\npitwall_response_cache_entries "
      << g.response_cache_entries << "\n";
  out << "# HELP pitwall_response_cache_bytes Bytes of the answers kept in memory.\n"
         "# TYPE pitwall_response_cache_bytes gauge\npitwall_response_cache_bytes "
      << g.response_cache_bytes << "\n";
  return out.str();
}

}  // namespace pitwall::server
