#pragma once
// A closed racing line read from the public CSV format of TUMFTM/racetrack-database (the files
// in ../shared/tracks/): one header line naming the columns, then one point per line, x/y in
// metres in a local planar frame, points in driving order, the first point on the start/finish
// line. The loop is stored open (the last point is one ~5 m step before the first, which is not
// repeated); an explicit repeat of the first point at the end is accepted and dropped.
//
// Parsing is plain text -> numbers with validation; reading the file is the caller's job
// (api/), so that the engine stays free of I/O. Every problem is an engine::InputError naming
// "<source>:<line>" and, where one applies, the column and the limit. The limits are the
// constants below; docs/tracks.md explains them.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace pitwall::engine::track {

// Columns a line file may have. x_m and y_m are required; the centerline files add the track
// widths (both or neither); slope_rad (uphill > 0) is our optional extension.
inline constexpr const char* kColumnX = "x_m";
inline constexpr const char* kColumnY = "y_m";
inline constexpr const char* kColumnWidthRight = "w_tr_right_m";
inline constexpr const char* kColumnWidthLeft = "w_tr_left_m";
inline constexpr const char* kColumnSlope = "slope_rad";

inline constexpr std::size_t kMinLinePoints = 10;  // fewer cannot describe a circuit
// The longest loop accepted (the Nordschleife is 20.8 km): longer ones are not circuits, and a
// loop of 1e308 m would overflow every sample count taken of it.
inline constexpr double kMaxLoopLengthM = 100000.0;
// Closing gap last -> first, in units of the median point spacing. The public files close with
// a gap of 0.999-1.001 spacings; more than 2 means the loop was cut or is not a loop.
inline constexpr double kMaxClosingGapSpacings = 2.0;
// Two points closer than this fraction of the median spacing are duplicates (zero-length
// segments make the heading, and so the curvature, undefined).
inline constexpr double kDuplicateSpacingFraction = 0.01;
inline constexpr double kMaxAbsSlopeRad = 0.35;  // 20 deg; Eau Rouge is about 0.17 rad
inline constexpr double kMaxWidthM = 100.0;

struct Raceline {
  std::string source;  // names the file in errors and reports
  std::vector<double> x_m;
  std::vector<double> y_m;
  bool has_widths = false;
  std::vector<double> width_right_m;  // empty unless has_widths
  std::vector<double> width_left_m;
  bool has_slope = false;
  std::vector<double> slope_rad;  // empty unless has_slope
  // 1-based file line of each point, for messages about derived quantities.
  std::vector<std::size_t> file_line;
  bool dropped_closing_repeat = false;  // the file repeated the first point at the end

  std::size_t size() const { return x_m.size(); }
};

// Parses and validates a line file's text. `source` names it in errors (usually its path).
// Throws InputError for: a missing or unknown header, missing/duplicate/unknown columns, rows
// with the wrong number of cells, non-numeric or non-finite cells, widths or slopes out of
// range, fewer than kMinLinePoints points, duplicate points, and a loop that is not closed.
Raceline parse_raceline_csv(std::string_view text, const std::string& source);

// Closed-loop arc length at each point (s[0] = 0) and the loop length including the closing
// segment last -> first.
struct ArcLength {
  std::vector<double> s_m;
  double length_m = 0.0;
};
ArcLength closed_arc_length(const std::vector<double>& x_m, const std::vector<double>& y_m);

}  // namespace pitwall::engine::track
