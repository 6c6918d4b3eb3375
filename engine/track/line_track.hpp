#pragma once
// A solver track (engine::Track) from a validated racing line: arc length, robust curvature
// (curvature.hpp), then cell means at a constant step (resample.hpp).
#include <string>

#include "engine/model/track.hpp"
#include "engine/track/curvature.hpp"
#include "engine/track/raceline.hpp"
#include "engine/track/resample.hpp"

namespace pitwall::engine::track {

// Steps outside this range are refused (InputError on `step_field`): below it the 5 m public
// points give no more detail, above it corners vanish into single samples.
inline constexpr double kMinStepM = 0.25;
inline constexpr double kMaxStepM = 50.0;

// Throws InputError naming `step_field` when step_m is outside [kMinStepM, kMaxStepM] or gives
// fewer than kMinLinePoints samples.
void check_step(double step_m, double length_m, const std::string& step_field);

struct LineTrackOptions {
  double step_m = 5.0;
  CurvatureOptions curvature;
  double pit_entry_m = -1.0;  // < 0: none
  double pit_exit_m = -1.0;
};

// The smoothed curvature of the line as a continuous periodic profile over its arc length
// (what track_from_line samples, and what the segment fit approximates).
PeriodicPiecewiseLinear line_curvature_profile(const Raceline& line,
                                               const CurvatureOptions& options);

// Samples the line at step S / round(S / step_m). Slope comes from the slope column when there
// is one (cell means, no smoothing), else 0. Pit positions must both be given or both be absent
// and lie in [0, S) (InputError on "pit_entry_m" / "pit_exit_m").
Track track_from_line(const Raceline& line, const std::string& name,
                      const LineTrackOptions& options);

// Checks pit positions against a loop length; fields name them in errors.
void check_pit_positions(double pit_entry_m, double pit_exit_m, double length_m,
                         const std::string& entry_field, const std::string& exit_field);

}  // namespace pitwall::engine::track
