#include "api/cpu_budget.hpp"

#include <sched.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace pitwall::api {
namespace {

namespace fs = std::filesystem;

std::optional<std::string> first_line(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line)) return std::nullopt;
  return line;
}

// A whole number of microseconds, nothing else on the line but blanks.
std::optional<long long> whole_number(const std::string& text) {
  std::istringstream in(text);
  long long value = 0;
  std::string rest;
  if (!(in >> value) || (in >> rest)) return std::nullopt;
  return value;
}

// CPUs of one cgroup's quota, nullopt when it has none (or the files say nothing readable).
std::optional<double> quota_v2(const fs::path& dir) {
  const auto line = first_line(dir / "cpu.max");
  if (!line) return std::nullopt;
  std::istringstream in(*line);
  std::string quota, period, rest;
  if (!(in >> quota >> period) || (in >> rest) || quota == "max") return std::nullopt;
  const auto q = whole_number(quota), p = whole_number(period);
  if (!q || !p || *q <= 0 || *p <= 0) return std::nullopt;
  return static_cast<double>(*q) / static_cast<double>(*p);
}

std::optional<double> quota_v1(const fs::path& dir) {
  const auto quota = first_line(dir / "cpu.cfs_quota_us");
  const auto period = first_line(dir / "cpu.cfs_period_us");
  if (!quota || !period) return std::nullopt;
  const auto q = whole_number(*quota), p = whole_number(*period);
  if (!q || !p || *q <= 0 || *p <= 0) return std::nullopt;  // -1: no quota
  return static_cast<double>(*q) / static_cast<double>(*p);
}

// The process's cgroup path for v2 ("0::/path") and for v1's cpu controller
// ("N:cpu,cpuacct:/path"), "/" when the file does not name one.
struct SelfPaths {
  std::string v2 = "/";
  std::string v1 = "/";
};
SelfPaths self_paths(const fs::path& file) {
  SelfPaths out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    const auto first = line.find(':');
    const auto second = first == std::string::npos ? first : line.find(':', first + 1);
    if (second == std::string::npos) continue;
    const auto controllers = line.substr(first + 1, second - first - 1);
    const auto path = line.substr(second + 1);
    if (line.substr(0, first) == "0" && controllers.empty()) {
      out.v2 = path;
      continue;
    }
    std::istringstream list(controllers);
    for (std::string c; std::getline(list, c, ',');) {
      if (c == "cpu") out.v1 = path;
    }
  }
  return out;
}

// The smallest quota from `base`/`path` up to `base`; a path missing under `base` is skipped.
template <typename Read>
std::optional<double> smallest_on_path(const fs::path& base, const std::string& path, Read read) {
  std::optional<double> least;
  auto take = [&](const fs::path& dir) {
    if (const auto q = read(dir); q && (!least || *q < *least)) least = q;
  };
  fs::path rel = fs::path(path).relative_path();
  for (;;) {
    take(base / rel);
    if (rel.empty()) break;
    rel = rel.parent_path();
  }
  return least;
}

}  // namespace

std::optional<double> cgroup_cpu_quota(const CgroupFiles& files) {
  const auto paths = self_paths(files.self_cgroup);
  std::optional<double> least = smallest_on_path(files.root, paths.v2, quota_v2);
  // v1 mounts the cpu controller on its own (cpu, or cpu,cpuacct with a cpu link).
  for (const char* mount : {"cpu", "cpu,cpuacct"}) {
    const auto dir = files.root / mount;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    if (const auto q = smallest_on_path(dir, paths.v1, quota_v1); q && (!least || *q < *least))
      least = q;
    break;
  }
  return least;
}

std::size_t affinity_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return static_cast<std::size_t>(n);
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

std::size_t available_cpus(const CgroupFiles& files, std::size_t affinity) {
  std::size_t n = std::max<std::size_t>(1, affinity);
  if (const auto quota = cgroup_cpu_quota(files)) {
    n = std::min(n, static_cast<std::size_t>(std::max(1.0, std::ceil(*quota - 1e-9))));
  }
  return n;
}

std::size_t available_cpus() {
  return available_cpus(CgroupFiles{}, affinity_cpus());
}

}  // namespace pitwall::api
