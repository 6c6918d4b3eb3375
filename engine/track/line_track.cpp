#include "engine/track/line_track.hpp"

#include <cmath>

#include <fmt/format.h>

#include "engine/model/error.hpp"
#include "engine/track/resample.hpp"

namespace pitwall::engine::track {
void check_step(double step_m, double length_m, const std::string& step_field) {
  if (!(step_m >= kMinStepM && step_m <= kMaxStepM)) {
    throw InputError(step_field, "step " + fmt::format("{:.3f}", step_m) + " m is out of range",
                     fmt::format("{:.3f}", kMinStepM) +
                         " m <= step <= " + fmt::format("{:.3f}", kMaxStepM) + " m");
  }
  if (sample_count(length_m, step_m) < kMinLinePoints) {
    throw InputError(
        step_field,
        "step " + fmt::format("{:.3f}", step_m) + " m leaves fewer than " +
            std::to_string(kMinLinePoints) + " samples on a " + fmt::format("{:.3f}", length_m) +
            " m loop",
        "step <= " + fmt::format("{:.3f}", length_m / static_cast<double>(kMinLinePoints)) + " m");
  }
}

void check_pit_positions(double pit_entry_m, double pit_exit_m, double length_m,
                         const std::string& entry_field, const std::string& exit_field) {
  const bool has_entry = pit_entry_m >= 0.0, has_exit = pit_exit_m >= 0.0;
  if (has_entry != has_exit) {
    throw InputError(has_entry ? exit_field : entry_field,
                     "a pit lane needs both its entry and its exit", "both or neither");
  }
  for (const auto& [v, field] : {std::pair{pit_entry_m, entry_field}, {pit_exit_m, exit_field}}) {
    if (!std::isfinite(v) || (v >= 0.0 && v >= length_m) || (v < 0.0 && v != -1.0)) {
      throw InputError(field, "position " + fmt::format("{:.3f}", v) + " m is not on the loop",
                       "0 <= s < " + fmt::format("{:.3f}", length_m) + " m (the loop length)");
    }
  }
  if (has_entry && pit_exit_m >= pit_entry_m) {
    // Eqs. (70)-(71) cap [entry, S] on the in-lap and [0, exit] on the out-lap: the pit lane
    // must straddle the start/finish line, so the exit comes before the entry in s.
    throw InputError(exit_field,
                     "pit exit " + fmt::format("{:.3f}", pit_exit_m) +
                         " m must come before pit entry " + fmt::format("{:.3f}", pit_entry_m) +
                         " m (the pit lane straddles the start/finish line)",
                     "pit exit < pit entry");
  }
}

PeriodicPiecewiseLinear line_curvature_profile(const Raceline& line,
                                               const CurvatureOptions& options) {
  const ArcLength arc = closed_arc_length(line.x_m, line.y_m);
  return PeriodicPiecewiseLinear::through_points(
      arc.s_m, smoothed_curvature(line.x_m, line.y_m, arc.s_m, arc.length_m, options),
      arc.length_m);
}

Track track_from_line(const Raceline& line, const std::string& name,
                      const LineTrackOptions& options) {
  const ArcLength arc = closed_arc_length(line.x_m, line.y_m);
  check_step(options.step_m, arc.length_m, "step_m");
  check_pit_positions(options.pit_entry_m, options.pit_exit_m, arc.length_m, "pit_entry_m",
                      "pit_exit_m");
  const std::size_t n = sample_count(arc.length_m, options.step_m);

  Track t;
  t.name = name;
  t.length_m = arc.length_m;
  t.step_m = arc.length_m / static_cast<double>(n);
  t.s_m.resize(n);
  for (std::size_t i = 0; i < n; ++i) t.s_m[i] = t.step_m * static_cast<double>(i);
  t.curvature_per_m = line_curvature_profile(line, options.curvature).cell_means(n);
  t.slope_rad = line.has_slope
                    ? PeriodicPiecewiseLinear::through_points(arc.s_m, line.slope_rad, arc.length_m)
                          .cell_means(n)
                    : std::vector<double>(n, 0.0);
  t.pit_entry_m = options.pit_entry_m < 0.0 ? -1.0 : options.pit_entry_m;
  t.pit_exit_m = options.pit_exit_m < 0.0 ? -1.0 : options.pit_exit_m;
  return t;
}

}  // namespace pitwall::engine::track
