#pragma once
// How many CPUs this process may use: the one answer every worker count is sized from (map
// builds, post-evaluation, the server's compute queue) when none is asked for.
// std::thread::hardware_concurrency() counts the machine's CPUs; a container limited to 2 CPUs
// on a 64-core node would start 64 solver processes that the kernel then throttles to 2 CPUs
// between them. The limit is the smallest of
//   - the CPUs the process may run on (sched_getaffinity: taskset, cpusets),
//   - the CFS quota of its cgroup and of every cgroup above it, rounded up: cgroup v2's
//     cpu.max ("<quota> <period>" or "max <period>") and v1's cpu.cfs_quota_us /
//     cpu.cfs_period_us (-1: none) in the cpu controller's hierarchy,
// and at least 1. A quota of 1.5 CPUs gives 2 workers (as the JVM and Go size theirs): the
// half-used CPU is worth more than the throttling costs.
#include <cstddef>
#include <filesystem>
#include <optional>

namespace pitwall::api {

// Where the cgroup files are read; the defaults are the kernel's, tests point them at fakes.
struct CgroupFiles {
  std::filesystem::path root = "/sys/fs/cgroup";  // v2 mount, or the v1 controllers' parent
  std::filesystem::path self_cgroup = "/proc/self/cgroup";  // this process's cgroup paths
};

// The CPU quota of the process's cgroups in CPUs (quota / period, the smallest along its path
// from its own cgroup up to the root), or nullopt when none is set or none can be read. A path
// of /proc/self/cgroup that is not under `root` (a container that sees only its own cgroup at
// the mount) is read from `root` up, which is then the container's own.
std::optional<double> cgroup_cpu_quota(const CgroupFiles& files = {});

// The CPUs sched_getaffinity allows this process (hardware_concurrency() if it fails), >= 1.
std::size_t affinity_cpus();

// min(affinity, ceil(quota)), at least 1.
std::size_t available_cpus(const CgroupFiles& files, std::size_t affinity);
// The same for this process: the default worker count.
std::size_t available_cpus();

}  // namespace pitwall::api
