#include "engine/track/corners.hpp"

#include <algorithm>
#include <cmath>

namespace pitwall::engine::track {

std::vector<Corner> find_corners(const Track& track, double min_curvature_per_m) {
  const std::size_t n = track.size();
  std::vector<Corner> corners;
  if (n == 0) return corners;
  const auto side = [&](std::size_t i) {
    const double k = track.curvature_per_m[i % n];
    if (std::abs(k) < min_curvature_per_m) return 0;
    return k > 0.0 ? 1 : -1;
  };
  // Start scanning at a sample that is not in a corner (or that starts one), so that a corner
  // across the start/finish line is found once, whole.
  std::size_t first = 0;
  while (first < n && side(first) != 0 && side(first + n - 1) == side(first)) ++first;
  if (first == n) return corners;  // one endless corner: no meaningful list
  for (std::size_t i = first; i < first + n;) {
    const int dir = side(i);
    if (dir == 0) {
      ++i;
      continue;
    }
    Corner c;
    c.direction = dir;
    c.s_start_m = static_cast<double>(i) * track.step_m - 0.5 * track.step_m;
    double k_max = 0.0;
    std::size_t j = i;
    for (; j < first + n && side(j) == dir; ++j) {
      const double k = std::abs(track.curvature_per_m[j % n]);
      if (k > k_max) {
        k_max = k;
        c.s_apex_m = static_cast<double>(j % n) * track.step_m;
      }
    }
    c.s_end_m = static_cast<double>(j) * track.step_m - 0.5 * track.step_m;
    if (c.s_start_m >= track.length_m) {
      c.s_start_m -= track.length_m;
      c.s_end_m -= track.length_m;
    }
    if (c.s_start_m < 0.0) {
      c.s_start_m += track.length_m;
      c.s_end_m += track.length_m;
    }
    c.min_radius_m = 1.0 / k_max;
    corners.push_back(c);
    i = j;
  }
  // Sort by apex position so the list reads from the start/finish line.
  std::sort(corners.begin(), corners.end(),
            [](const Corner& a, const Corner& b) { return a.s_apex_m < b.s_apex_m; });
  return corners;
}

}  // namespace pitwall::engine::track
