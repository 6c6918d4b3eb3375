#pragma once
// Longitudinal acceleration from a measured speed trace. The public timing feed samples speed at
// about 4 Hz and rounds it to 1 km/h, so a difference quotient of neighbouring samples has noise
// of about (0.28 m/s) / (0.25 s) = 1.1 m/s^2. A local quadratic fit in time (a Savitzky-Golay
// filter for uneven sampling, with tricube weights) over +-half_window_s keeps the shape of a
// 2-3 s braking phase and averages the rounding down.
#include <vector>

namespace pitwall::engine::ident {

struct SmoothedTrace {
  std::vector<double> speed_mps;          // the local fit's value at each sample
  std::vector<double> acceleration_mps2;  // its slope
};

// time_s strictly increasing, same length as speed_mps (>= 3 samples). A window holding fewer
// than 4 samples is widened to the nearest 4.
SmoothedTrace smooth_speed_trace(const std::vector<double>& time_s,
                                 const std::vector<double>& speed_mps, double half_window_s);

}  // namespace pitwall::engine::ident
