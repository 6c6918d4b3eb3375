#include "server/metrics.hpp"

#include <sstream>

#include "api/version.hpp"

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
  out << "# HELP pitwall_build_info The running software's version (always 1).\n"
         "# TYPE pitwall_build_info gauge\n"
         "pitwall_build_info{version=\""
      << label(std::string(api::kVersion)) << "\"} 1\n";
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
  // Unlabelled series: one HELP, TYPE and value each.
  auto series = [&out](const char* name, const char* type, const char* help, auto value) {
    out << "# HELP " << name << ' ' << help << "\n# TYPE " << name << ' ' << type << '\n'
        << name << ' ' << value << '\n';
  };
  series("pitwall_solver_seconds_total", "counter", "Wall time spent in solver worker tasks.",
         solver_seconds_);
  series("pitwall_queue_depth", "gauge", "Compute tasks waiting for a worker.", g.queue_depth);
  series("pitwall_queue_running", "gauge", "Compute tasks running in workers.", g.queue_running);
  series("pitwall_queue_capacity", "gauge",
         "Compute tasks that may wait before requests are refused.", g.queue_capacity);
  series("pitwall_workers", "gauge", "Solver worker processes.", g.workers);
  series("pitwall_response_cache_hits_total", "counter",
         "Stored plans and sweeps answered from memory.", g.response_cache_hits);
  series("pitwall_response_cache_misses_total", "counter",
         "Lookups of stored answers not in memory.", g.response_cache_misses);
  series("pitwall_response_cache_evictions_total", "counter",
         "Answers dropped to stay in the bound.", g.response_cache_evictions);
  series("pitwall_response_cache_entries", "gauge", "Answers kept in memory.",
         g.response_cache_entries);
  series("pitwall_response_cache_bytes", "gauge", "Bytes of the answers kept in memory.",
         g.response_cache_bytes);
  return out.str();
}

}  // namespace pitwall::server
