#pragma once
// Curvature of a closed racing line, robust to the apex spikes of the public racelines.
//
// Method (docs/tracks.md, "Curvature"):
//  1. Raw curvature at each point: the signed Menger curvature of the point and its two
//     neighbours, 4 * area / (product of the three side lengths). It is exact (1/R) for points
//     on a circle whatever their spacing, and 0 on a straight.
//  2. Optionally (off by default), a periodic running median over the points within
//     +/- median_half_width_m. It deletes an isolated one-point outlier (a bad GPS fix) but
//     clips every apex and, on jittered points, breaks the zero-sum +2d, -d, -d pattern that a
//     point off the line by d makes, leaving a bias that the Gaussian cannot average out; on
//     the public racelines it removes no more than the Gaussian alone (docs/tracks.md).
//  3. A periodic Gaussian filter in arc length, standard deviation gaussian_sigma_m (7.5 m),
//     truncated at 4 sigma, each point weighted by the path length it stands for. It is
//     linear, so it keeps the integral of the curvature (the heading change), a constant
//     curvature and a linear ramp exactly; it averages jitter out and flattens the public
//     racelines' apex spikes one to three points wide to 27 %, 50 % and 70 % of their height,
//     spread over ~30 m, so that no single sample dictates a corner's apex speed.
// Widths are in metres, not samples, so the result does not depend on the file's spacing.
// The smoothing lowers the apex curvature of the tightest public corners (R 18-25 m) by
// 10-17 % and shortens the QSS lap by about 1 % against the raw points (docs/tracks.md).
#include <vector>

namespace pitwall::engine::track {

struct CurvatureOptions {
  double median_half_width_m = 0.0;  // 0: no median
  double gaussian_sigma_m = 7.5;     // 0: no Gaussian
};

// Signed Menger curvature at each point of a closed polyline (left turn > 0).
std::vector<double> menger_curvature_closed(const std::vector<double>& x_m,
                                            const std::vector<double>& y_m);

// Running median over 2k + 1 consecutive values, wrapping around the loop.
std::vector<double> periodic_median(const std::vector<double>& values, std::size_t half_window);

// Gaussian filter on a periodic profile sampled at increasing s_m (s_m[0] = 0) on a loop of
// length period_m.
std::vector<double> periodic_gaussian(const std::vector<double>& s_m,
                                      const std::vector<double>& values, double period_m,
                                      double sigma_m);

// Steps 1-3 above for a closed polyline with point arc lengths s_m and loop length period_m.
std::vector<double> smoothed_curvature(const std::vector<double>& x_m,
                                       const std::vector<double>& y_m,
                                       const std::vector<double>& s_m, double period_m,
                                       const CurvatureOptions& options);

}  // namespace pitwall::engine::track
