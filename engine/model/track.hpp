#pragma once
// A track as the solvers see it: the racing line sampled at a constant step along the path,
// with curvature and slope at each sample. Built from a segment description or a public
// racing-line CSV by engine/track/.
#include <string>
#include <vector>

namespace pitwall::engine {

// A range of the line [start_m, end_m) along s; start_m > end_m wraps across s = 0 (the line).
struct TrackZone {
  double start_m = 0.0;
  double end_m = 0.0;
  bool contains(double s_m) const {
    return start_m <= end_m ? (s_m >= start_m && s_m < end_m) : (s_m >= start_m || s_m < end_m);
  }
};

struct Track {
  std::string name;
  double length_m = 0.0;                // closed-loop length S of the driven line
  double step_m = 0.0;                  // sample spacing; samples sit at s = i * step_m, i = 0..n-1
  std::vector<double> s_m;              // n samples, s_m[0] = 0, s_m[n-1] = S - step
  std::vector<double> curvature_per_m;  // gamma(s), signed (left turn > 0)
  std::vector<double> slope_rad;        // theta(s), uphill > 0
  double pit_entry_m = -1.0;            // s where the pit lane leaves the line (eq. 70); < 0: none
  double pit_exit_m = -1.0;             // s where it rejoins (eq. 71); < 0: none
  // N of a race on the circuit (the nominal allocation of §V divides the race fuel by it);
  // 0: unknown. Track data, not geometry: the sampled track's content hash leaves it out.
  int race_laps = 0;
  // Active-aero activation zones (2026 B7.1): where a car with a Straight Mode runs it, under
  // rules with active aero. Track data like race_laps: it changes a lap only for such a car and
  // rules, and is part of what identifies a problem only then (docs/model.md, "Active aero").
  std::vector<TrackZone> straight_mode_zones;

  std::size_t size() const { return s_m.size(); }
  bool has_pit_lane() const { return pit_entry_m >= 0.0 && pit_exit_m >= 0.0; }
  bool in_straight_mode_zone(double at_m) const {
    for (const TrackZone& z : straight_mode_zones)
      if (z.contains(at_m)) return true;
    return false;
  }
};

}  // namespace pitwall::engine
