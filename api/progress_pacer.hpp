#pragma once
// Paces progress reports of long solves: an NLP iterates every few milliseconds on a small
// problem and every second on a whole race, and whoever reads the reports (a terminal, the job
// store behind an event stream) wants a steady few per second at most. Milestones (the end of a
// stage) always pass.
#include <chrono>

namespace pitwall::api {

class ProgressPacer {
 public:
  explicit ProgressPacer(double interval_s) : interval_(interval_s) {}

  // Whether to report now: a milestone, the first report, or the interval since the last one
  // has passed.
  bool due(bool milestone = false) {
    const auto now = Clock::now();
    if (!milestone && reported_ && std::chrono::duration<double>(now - last_).count() < interval_)
      return false;
    reported_ = true;
    last_ = now;
    return true;
  }

 private:
  using Clock = std::chrono::steady_clock;
  double interval_;
  bool reported_ = false;
  Clock::time_point last_;
};

}  // namespace pitwall::api
