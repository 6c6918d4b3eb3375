#pragma once
// Where the measured samples lie on the racing line. The timing feed's distance is the integral
// of its speed and its lap starts at the timing line, so it differs from the line's arc length
// by a scale (a 5.40 km feed lap on a 5.36 km line) and a shift (the line's s = 0 is not exactly
// the timing line). The scale is the ratio of the two lap lengths; the shift is the one that
// best correlates the measured speed with a reference speed profile on the line (the start
// car's QSS lap): corners sit at the same places whatever the car.
#include <vector>

#include "engine/ident/car_fit.hpp"

namespace pitwall::engine::ident {

// s wrapped into [0, length_m).
double wrap_on_line(double s_m, double length_m);

// s_line = scale * d + shift, wrapped into [0, length_m).
std::vector<double> positions_on_line(const MeasuredLap& lap, const AlignmentResult& alignment,
                                      double length_m);

// Linear interpolation of a periodic profile given at s_m (ascending, in [0, length_m)), the
// profile closing from its last sample back to its first at length_m.
double periodic_interpolate(const std::vector<double>& s_m, const std::vector<double>& y,
                            double length_m, double at_m);

// The shift in [-max_shift_m, max_shift_m] of highest Pearson correlation between the measured
// speed and the reference profile (1 m grid, then a parabola through the best three).
AlignmentResult align_to_reference(const MeasuredLap& lap, double length_m,
                                   const std::vector<double>& reference_s_m,
                                   const std::vector<double>& reference_v_mps, double max_shift_m);

}  // namespace pitwall::engine::ident
