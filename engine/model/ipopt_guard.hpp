#pragma once
// One Ipopt solve per process at a time. Debian's Ipopt 3.11.9 with MUMPS is not thread-safe:
// two solves in threads of one process crash, even with a lock around the solve call alone, so
// every Ipopt user (lap solver, race solver) takes this one guard and refuses to start, with a
// named "busy" status, while another solve runs. Parallel work uses worker processes.
#include <atomic>

namespace pitwall::engine {

class IpoptSolveGuard {
 public:
  IpoptSolveGuard() : acquired_(!flag().exchange(true)) {}
  ~IpoptSolveGuard() {
    if (acquired_) flag().store(false);
  }
  IpoptSolveGuard(const IpoptSolveGuard&) = delete;
  IpoptSolveGuard& operator=(const IpoptSolveGuard&) = delete;
  bool acquired() const { return acquired_; }

 private:
  static std::atomic<bool>& flag() {
    static std::atomic<bool> solving{false};
    return solving;
  }
  bool acquired_;
};

}  // namespace pitwall::engine
