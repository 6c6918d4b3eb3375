#include "engine/qss/apexes.hpp"

#include <algorithm>

namespace pitwall::engine::qss {

std::vector<std::size_t> find_apexes(const std::vector<double>& v, double prominence,
                                     FlatApex flat) {
  const std::size_t n = v.size();
  std::vector<std::size_t> out;
  if (n == 0) return out;
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  if (*lo == *hi) return {0};
  auto prev = [n](std::size_t i) { return (i + n - 1) % n; };
  auto next = [n](std::size_t i) { return (i + 1) % n; };
  for (std::size_t i = 0; i < n; ++i) {
    if (!(v[prev(i)] > v[i])) continue;  // not the first sample of a descent's bottom
    std::size_t end = i;                 // last sample of a flat bottom
    while (v[next(end)] == v[i]) end = next(end);
    if (!(v[next(end)] > v[i])) continue;  // still descending: not a minimum
    // Highest speed on each side before the profile drops below v[i].
    double left_peak = v[i];
    for (std::size_t k = prev(i), steps = 0; steps + 1 < n && v[k] >= v[i]; k = prev(k), ++steps) {
      left_peak = std::max(left_peak, v[k]);
    }
    double right_peak = v[i];
    for (std::size_t k = next(end), steps = 0; steps + 1 < n && v[k] >= v[i];
         k = next(k), ++steps) {
      right_peak = std::max(right_peak, v[k]);
    }
    if (std::min(left_peak, right_peak) - v[i] >= prominence)
      out.push_back(flat == FlatApex::kFirst ? i : end);
  }
  // A flat minimum across the lap's start ends at a low index: keep the apexes in order.
  if (flat == FlatApex::kLast) std::sort(out.begin(), out.end());
  return out;
}

}  // namespace pitwall::engine::qss
