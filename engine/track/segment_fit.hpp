#pragma once
// Deriving a compact segment description from a curvature profile (docs/tracks.md, "Segment
// fitting"). Deterministic: the same profile and options give the same segments bit for bit.
//
// Method: the loop is cut into n cells of width h = S / n starting at the start/finish line;
// each cell carries the profile's mean curvature k_i. An exact dynamic programme chooses the
// cut points (at cell boundaries) and one straight line k(s) = a + b s per piece to minimise
//     sum_i w_i (k_i - line(s_i))^2  +  segment_cost_m * (number of pieces),
//     w_i = h / (|k_i| + k_floor)^2 * (1 + apex_weight * (|k_i| / k_peak,i)^8),
// i.e. the relative curvature error (the apex speed goes as k^-1/2, and faster with downforce),
// with a floor that stops near-straight noise from buying segments, and extra weight on the
// cells within a few percent of their corner's peak curvature k_peak,i (the largest |k| within
// apex_half_width_m), where the minimum speed of the corner is set. Without that emphasis a
// rounded apex is fitted by two lines whose joint overshoots the peak by 3-6 %, and at an F1
// car's downforce a 4 % curvature error at a 130 m radius costs 4 % of apex speed.
// Each piece then becomes a straight (|k| <= straight_max at both ends and a heading change
// below straight_max_heading_rad: k = 0), an arc (end curvatures within arc_max_relative_change
// of each other: the weighted mean curvature, radius rounded to 1 cm) or a clothoid (its two end
// curvatures, rounded to 1e-6 1/m). Cut points are rounded to 0.1 m of s (the last one is the
// loop length to the millimetre), so the lengths add up to the line's length.
#include <vector>

#include "engine/track/segments.hpp"

namespace pitwall::engine::track {

struct FitOptions {
  double segment_cost_m = 0.1;
  double curvature_floor_per_m = 0.002;  // R = 500 m
  double apex_weight = 30.0;
  double apex_half_width_m = 30.0;
  double straight_max_curvature_per_m = 0.0003;  // R > 3333 m
  double straight_max_heading_rad = 0.03;        // 1.7 deg
  double arc_max_relative_change = 0.1;
};

struct FitQuality {
  double rms_relative_error = 0.0;  // over cells: (fit - k) / (|k| + floor)
  double max_abs_error_per_m = 0.0;
  double heading_change_profile_rad = 0.0;   // integral of the profile
  double heading_change_segments_rad = 0.0;  // integral of the fitted segments
};

// `cell_curvature_per_m[i]` is the mean curvature over [i h, (i + 1) h), h = length_m / n.
std::vector<Segment> fit_segments(const std::vector<double>& cell_curvature_per_m, double length_m,
                                  const FitOptions& options);

FitQuality fit_quality(const std::vector<double>& cell_curvature_per_m, double length_m,
                       const std::vector<Segment>& segments, double curvature_floor_per_m);

}  // namespace pitwall::engine::track
