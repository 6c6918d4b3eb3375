#pragma once
// One race solve per process at a time (Ipopt 3.11.9 + MUMPS are not thread-safe). The same
// idea as engine/lap's guard, whose flag is private to lap_solver.cpp; one shared guard for
// every Ipopt user would be better (see docs/race.md).
#include <atomic>

namespace pitwall::engine::race {

class SolveGuard {
 public:
  SolveGuard() : acquired_(!flag().exchange(true)) {}
  ~SolveGuard() {
    if (acquired_) flag().store(false);
  }
  SolveGuard(const SolveGuard&) = delete;
  SolveGuard& operator=(const SolveGuard&) = delete;
  bool acquired() const { return acquired_; }

 private:
  static std::atomic<bool>& flag() {
    static std::atomic<bool> solving{false};
    return solving;
  }
  bool acquired_;
};

}  // namespace pitwall::engine::race
