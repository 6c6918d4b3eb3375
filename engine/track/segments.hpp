#pragma once
// A track as a compact segment description: straights, constant-radius arcs and clothoids
// (curvature linear in s), in driving order from the start/finish line, plus the pit-lane
// positions. The built-in tracks (data/tracks/*.json) are stored this way and derived
// reproducibly from the public racing lines by `pitwall track derive` (segment_fit.hpp).
// The profile gamma(s) is piecewise linear and may jump between segments; it is sampled to an
// engine::Track at any step by cell means (resample.hpp), which keeps the heading change exact.
#include <string>
#include <vector>

#include "engine/model/track.hpp"

namespace pitwall::engine::track {

enum class SegmentKind { kStraight, kArc, kClothoid };

const char* to_string(SegmentKind kind);

struct Segment {
  SegmentKind kind = SegmentKind::kStraight;
  double length_m = 0.0;
  // Signed curvature (left turn > 0) at the segment's start and end: both 0 on a straight,
  // equal (+-1/R) on an arc, linear in between on a clothoid.
  double curvature_start_per_m = 0.0;
  double curvature_end_per_m = 0.0;
  double slope_rad = 0.0;  // constant over the segment, uphill > 0
};

// Provenance of a derived description: what it was derived from and with which settings, so
// that re-running the derivation reproduces it exactly.
struct DerivationRecord {
  std::string line_file;       // the line's path as given to the derive command
  double line_length_m = 0.0;  // that line's closed-loop length
  double step_m = 0.0;         // fitting grid step (requested)
  double median_half_width_m = 0.0;
  double gaussian_sigma_m = 0.0;
  double segment_cost_m = 0.0;
  double curvature_floor_per_m = 0.0;
  double apex_weight = 0.0;
  double apex_half_width_m = 0.0;
  double straight_max_curvature_per_m = 0.0;
  double straight_max_heading_rad = 0.0;
  double arc_max_relative_change = 0.0;
};

struct SegmentDescription {
  std::string name;
  bool derived = false;  // `derivation` is meaningful
  DerivationRecord derivation;
  double pit_entry_m = -1.0;  // < 0: none; else 0 <= exit < entry < length
  double pit_exit_m = -1.0;
  int race_laps = 0;  // the circuit's race laps (Track::race_laps); 0: unknown
  // Active-aero activation zones (Track::straight_mode_zones), on this description's s.
  std::vector<TrackZone> straight_mode_zones;
  std::vector<Segment> segments;

  double length_m() const;
};

// Limits on a description's values (docs/tracks.md).
inline constexpr double kMaxSegmentCurvaturePerM = 0.2;  // R >= 5 m
inline constexpr double kMinSegmentLengthM = 0.01;
inline constexpr double kMaxSegmentSlopeRad = 0.35;
inline constexpr std::size_t kMinSegments = 1;

// Throws InputError naming "<source>: segments[i].<field>" (or the pit fields) for a length not
// positive, a curvature beyond the limit, an arc with unequal end curvatures, a straight with
// curvature, a slope out of range, a loop shorter than kMinLinePoints * 1 m, or pit positions
// off the loop.
void validate(const SegmentDescription& description, const std::string& source);

// The solver track at step S / round(S / step_m). Validates first (InputError naming `source`)
// and checks the step (InputError naming `step_field`).
Track sample_segments(const SegmentDescription& description, double step_m,
                      const std::string& source, const std::string& step_field);

// Counts by kind, for reports.
struct SegmentCounts {
  std::size_t straights = 0, arcs = 0, clothoids = 0;
  std::size_t total() const { return straights + arcs + clothoids; }
};
SegmentCounts count_segments(const SegmentDescription& description);

}  // namespace pitwall::engine::track
