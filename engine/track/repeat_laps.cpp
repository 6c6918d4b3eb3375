#include "engine/track/repeat_laps.hpp"

#include <cstddef>

namespace pitwall::engine::track {

Track repeat_laps(const Track& lap, int laps) {
  Track run = lap;
  if (laps <= 1) return run;
  const std::size_t n = lap.size();
  const double length = lap.length_m;
  run.length_m = length * laps;
  run.s_m.resize(n * static_cast<std::size_t>(laps));
  run.curvature_per_m.resize(run.s_m.size());
  run.slope_rad.resize(run.s_m.size());
  for (int l = 0; l < laps; ++l)
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = static_cast<std::size_t>(l) * n + i;
      run.s_m[j] = static_cast<double>(j) * lap.step_m;
      run.curvature_per_m[j] = lap.curvature_per_m[i];
      run.slope_rad[j] = lap.slope_rad[i];
    }
  run.straight_mode_zones.clear();
  for (int l = 0; l < laps; ++l) {
    const double offset = length * l;
    for (const TrackZone& z : lap.straight_mode_zones) {
      if (z.start_m <= z.end_m) {
        run.straight_mode_zones.push_back({z.start_m + offset, z.end_m + offset});
      } else if (l + 1 < laps) {  // across this lap's end into the next lap
        run.straight_mode_zones.push_back({z.start_m + offset, z.end_m + offset + length});
      } else {  // across the run's end: wraps to its start, as the lap's zone did
        run.straight_mode_zones.push_back({z.start_m + offset, z.end_m});
      }
    }
  }
  return run;
}

}  // namespace pitwall::engine::track
