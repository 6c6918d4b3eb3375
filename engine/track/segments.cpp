#include "engine/track/segments.hpp"

#include <cmath>

#include <fmt/format.h>

#include "engine/model/error.hpp"
#include "engine/track/line_track.hpp"
#include "engine/track/raceline.hpp"
#include "engine/track/resample.hpp"

namespace pitwall::engine::track {
const char* to_string(SegmentKind kind) {
  switch (kind) {
    case SegmentKind::kStraight:
      return "straight";
    case SegmentKind::kArc:
      return "arc";
    case SegmentKind::kClothoid:
      return "clothoid";
  }
  return "?";
}

double SegmentDescription::length_m() const {
  double total = 0.0;
  for (const auto& s : segments) total += s.length_m;
  return total;
}

void validate(const SegmentDescription& d, const std::string& source) {
  std::vector<FieldProblem> problems;
  if (d.segments.size() < kMinSegments) {
    problems.push_back({source + ": segments", "is empty", "at least one segment"});
  }
  for (std::size_t i = 0; i < d.segments.size(); ++i) {
    const Segment& s = d.segments[i];
    // The member of the segment file: "<source>: segments/<i>/<key>" (a JSON pointer).
    const std::string at = source + ": segments/" + std::to_string(i);
    if (!(s.length_m >= kMinSegmentLengthM && s.length_m <= kMaxLoopLengthM)) {
      problems.push_back({at + "/length_m",
                          "length " + fmt::format("{:.6g}", s.length_m) + " m is not allowed",
                          fmt::format("{:.6g}", kMinSegmentLengthM) +
                              " m <= length <= " + fmt::format("{:.6g}", kMaxLoopLengthM) + " m"});
    }
    for (const auto& [k, name] : {std::pair{s.curvature_start_per_m, "curvature_start_per_m"},
                                  std::pair{s.curvature_end_per_m, "curvature_end_per_m"}}) {
      if (!(std::isfinite(k) && std::abs(k) <= kMaxSegmentCurvaturePerM)) {
        problems.push_back(
            {at + "/" + name, "curvature " + fmt::format("{:.6g}", k) + " 1/m is out of range",
             "|curvature| <= " + fmt::format("{:.6g}", kMaxSegmentCurvaturePerM) +
                 " 1/m (radius >= " + fmt::format("{:.6g}", 1.0 / kMaxSegmentCurvaturePerM) +
                 " m)"});
      }
    }
    if (s.kind == SegmentKind::kStraight &&
        (s.curvature_start_per_m != 0.0 || s.curvature_end_per_m != 0.0)) {
      problems.push_back({at, "a straight has curvature", "curvature 0"});
    }
    if (s.kind == SegmentKind::kArc &&
        (s.curvature_start_per_m != s.curvature_end_per_m || s.curvature_start_per_m == 0.0)) {
      problems.push_back({at, "an arc needs one non-zero curvature", "radius > 0"});
    }
    if (!(std::isfinite(s.slope_rad) && std::abs(s.slope_rad) <= kMaxSegmentSlopeRad)) {
      problems.push_back({at + "/slope_rad",
                          "slope " + fmt::format("{:.6g}", s.slope_rad) + " rad is out of range",
                          "|slope| <= " + fmt::format("{:.6g}", kMaxSegmentSlopeRad) + " rad"});
    }
  }
  if (!problems.empty()) throw InputError(std::move(problems));
  const double length = d.length_m();
  if (length < static_cast<double>(kMinLinePoints) || length > kMaxLoopLengthM) {
    throw InputError(source + ": segments",
                     "total length " + fmt::format("{:.6g}", length) + " m is not allowed",
                     std::to_string(kMinLinePoints) +
                         " m <= length <= " + fmt::format("{:.6g}", kMaxLoopLengthM) + " m");
  }
  check_pit_positions(d.pit_entry_m, d.pit_exit_m, length, source + ": pit_entry_m",
                      source + ": pit_exit_m");
  for (std::size_t i = 0; i < d.straight_mode_zones.size(); ++i) {
    const TrackZone& z = d.straight_mode_zones[i];
    if (!(z.start_m >= 0.0 && z.start_m < length && z.end_m >= 0.0 && z.end_m <= length &&
          z.start_m != z.end_m)) {
      problems.push_back({source + ": straight_mode_zones/" + std::to_string(i),
                          "[" + fmt::format("{:.6g}", z.start_m) + ", " +
                              fmt::format("{:.6g}", z.end_m) + ") m is not a range of the line",
                          "0 <= start_m < " + fmt::format("{:.6g}", length) +
                              " m, 0 <= end_m <= length, start_m != end_m (start_m > end_m "
                              "wraps across the line)"});
    }
  }
  if (!problems.empty()) throw InputError(std::move(problems));
}

Track sample_segments(const SegmentDescription& d, double step_m, const std::string& source,
                      const std::string& step_field) {
  validate(d, source);
  const double length = d.length_m();
  check_step(step_m, length, step_field);
  std::vector<double> knots, k_start, k_end, slope;
  double s = 0.0;
  for (const auto& seg : d.segments) {
    knots.push_back(s);
    k_start.push_back(seg.curvature_start_per_m);
    k_end.push_back(seg.curvature_end_per_m);
    slope.push_back(seg.slope_rad);
    s += seg.length_m;
  }
  const std::size_t n = sample_count(length, step_m);
  Track t;
  t.name = d.name;
  t.length_m = length;
  t.step_m = length / static_cast<double>(n);
  t.s_m.resize(n);
  for (std::size_t i = 0; i < n; ++i) t.s_m[i] = t.step_m * static_cast<double>(i);
  t.curvature_per_m = PeriodicPiecewiseLinear(knots, k_start, k_end, length).cell_means(n);
  t.slope_rad = PeriodicPiecewiseLinear(knots, slope, slope, length).cell_means(n);
  t.pit_entry_m = d.pit_entry_m < 0.0 ? -1.0 : d.pit_entry_m;
  t.pit_exit_m = d.pit_exit_m < 0.0 ? -1.0 : d.pit_exit_m;
  t.race_laps = d.race_laps;
  t.straight_mode_zones = d.straight_mode_zones;
  return t;
}

SegmentCounts count_segments(const SegmentDescription& d) {
  SegmentCounts c;
  for (const auto& s : d.segments) {
    if (s.kind == SegmentKind::kStraight) ++c.straights;
    if (s.kind == SegmentKind::kArc) ++c.arcs;
    if (s.kind == SegmentKind::kClothoid) ++c.clothoids;
  }
  return c;
}

}  // namespace pitwall::engine::track
