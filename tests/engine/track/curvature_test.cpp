// Curvature of sampled lines: exact on circles and straights, robust to noise and to apex
// spikes one to three points wide (engine/track/curvature.hpp states the method).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "engine/track/curvature.hpp"
#include "engine/track/line_track.hpp"
#include "engine/track/raceline.hpp"
#include "track_test_util.hpp"

namespace pitwall {
namespace {

using engine::track::CurvatureOptions;
using engine::track::LineTrackOptions;

double max_deviation(const std::vector<double>& k, double expected) {
  double worst = 0.0;
  for (double v : k) worst = std::max(worst, std::abs(v - expected));
  return worst;
}

class CircleCurvature : public ::testing::TestWithParam<double> {};

TEST_P(CircleCurvature, IsOneOverRadius) {
  const double radius = GetParam();
  // About 5 m between points, as in the public files.
  const auto n = static_cast<std::size_t>(std::round(2.0 * std::numbers::pi * radius / 5.0));
  for (const bool clockwise : {false, true}) {
    const auto line = test::circle_line(radius, n, clockwise);
    const double expected = (clockwise ? -1.0 : 1.0) / radius;
    // Menger curvature is exact for points on a circle, and the filters keep a constant.
    EXPECT_LT(max_deviation(engine::track::menger_curvature_closed(line.x_m, line.y_m), expected),
              1e-9 / radius);
    for (const double step : {1.0, 5.0, 12.5}) {
      LineTrackOptions options;
      options.step_m = step;
      const auto track = engine::track::track_from_line(line, "circle", options);
      EXPECT_LT(max_deviation(track.curvature_per_m, expected), 1e-9 / radius)
          << "R " << radius << " step " << step;
    }
  }
}

TEST_P(CircleCurvature, WithSmallNoiseStaysNearOneOverRadius) {
  const double radius = GetParam();
  const auto n = static_cast<std::size_t>(std::round(2.0 * std::numbers::pi * radius / 5.0));
  // Points jittered radially by up to 2 cm: the raw 3-point curvature scatters by several
  // percent (at 5 m spacing a 2 cm offset bends the line by ~2 * 0.02 / 25 = 0.0016 1/m).
  const auto line = test::circle_line(radius, n, false, 0.02, 7);
  const double expected = 1.0 / radius;
  const double raw =
      max_deviation(engine::track::menger_curvature_closed(line.x_m, line.y_m), expected);
  LineTrackOptions options;
  const auto track = engine::track::track_from_line(line, "circle", options);
  const double smoothed = max_deviation(track.curvature_per_m, expected);
  EXPECT_GT(raw, 5e-4);                           // the noise is real...
  EXPECT_LT(smoothed, 2.5e-4) << "R " << radius;  // ...and the smoothing removes most of it
  EXPECT_LT(smoothed, raw / 8.0);
}

INSTANTIATE_TEST_SUITE_P(Radii, CircleCurvature, ::testing::Values(50.0, 200.0));

TEST(StraightCurvature, IsZero) {
  // Three collinear points, any spacing.
  const std::vector<double> x{0.0, 3.0, 10.0, 5.0}, y{0.0, 0.0, 0.0, 40.0};
  const auto k = engine::track::menger_curvature_closed(x, y);
  EXPECT_EQ(k[1], 0.0);
}

TEST(StadiumCurvature, StraightsZeroArcsOneOverRadius) {
  const double straight = 300.0, radius = 80.0;
  const auto line = test::stadium_line(straight, radius, 5.0);
  LineTrackOptions options;
  options.step_m = 2.0;
  const auto track = engine::track::track_from_line(line, "stadium", options);
  const double arc = std::numbers::pi * radius;
  // Away from the joints by more than the filter reach (Gaussian 4 sigma 30 m + interpolation
  // 5 m + half a cell, with margin).
  const double margin = 45.0;
  for (std::size_t i = 0; i < track.size(); ++i) {
    const double s = track.s_m[i];
    const double in_lap = std::fmod(s, straight + arc);
    if (in_lap > margin && in_lap < straight - margin) {
      EXPECT_NEAR(track.curvature_per_m[i], 0.0, 1e-8) << "s " << s;
    } else if (in_lap > straight + margin && in_lap < straight + arc - margin) {
      EXPECT_NEAR(track.curvature_per_m[i], 1.0 / radius, 1e-5) << "s " << s;
    }
  }
}

// A constant curvature with one bump of +50 % that is w samples wide, at 5 m spacing.
std::vector<double> spiked_profile(std::size_t n, double base, std::size_t width) {
  std::vector<double> k(n, base);
  for (std::size_t w = 0; w < width; ++w) k[n / 2 + w] = 1.5 * base;
  return k;
}

struct SpikeCase {
  std::vector<double> s;
  double period = 0.0;
  explicit SpikeCase(std::size_t n) : s(n), period(5.0 * static_cast<double>(n)) {
    for (std::size_t i = 0; i < n; ++i) s[i] = 5.0 * static_cast<double>(i);
  }
};

TEST(ApexSpikes, GaussianFlattensSpikesOneToThreePointsWide) {
  const std::size_t n = 200;
  const double base = 1.0 / 100.0;
  const SpikeCase c(n);
  const CurvatureOptions defaults;  // the import default: Gaussian 7.5 m, no median
  EXPECT_EQ(defaults.median_half_width_m, 0.0);
  // Height of what is left of the spike, as a fraction of the spike's height (0.5 * base).
  const auto residual = [&](std::size_t width) {
    const auto k = engine::track::periodic_gaussian(c.s, spiked_profile(n, base, width), c.period,
                                                    defaults.gaussian_sigma_m);
    return max_deviation(k, base) / (0.5 * base);
  };
  EXPECT_LT(residual(1), 0.30);
  EXPECT_LT(residual(2), 0.55);
  EXPECT_LT(residual(3), 0.75);
  EXPECT_GT(residual(3), 0.5);  // a 15 m wide bump is partly geometry: it is kept in part
  // A one-point jitter (a point off the line: +2d, -d, -d in curvature) nearly vanishes.
  std::vector<double> jitter(n, base);
  jitter[100] += 0.004, jitter[99] -= 0.002, jitter[101] -= 0.002;
  const auto g = engine::track::periodic_gaussian(c.s, jitter, c.period, defaults.gaussian_sigma_m);
  EXPECT_LT(max_deviation(g, base), 0.15 * 0.004);
}

TEST(ApexSpikes, OptionalMedianRemovesAnIsolatedOutlierButBiasesJitter) {
  const std::size_t n = 200;
  const double base = 1.0 / 100.0;
  const SpikeCase c(n);
  const auto med_then_gauss = [&](const std::vector<double>& k) {
    return engine::track::periodic_gaussian(c.s, engine::track::periodic_median(k, 1), c.period,
                                            7.5);
  };
  EXPECT_LT(max_deviation(med_then_gauss(spiked_profile(n, base, 1)), base), 1e-15);
  // ...but it clips the +2d of a jitter and keeps the two -d: a net bias is left, larger than
  // the Gaussian alone leaves (why the median is off by default).
  std::vector<double> jitter(n, base);
  jitter[100] += 0.004, jitter[99] -= 0.002, jitter[101] -= 0.002;
  const double with_median = max_deviation(med_then_gauss(jitter), base);
  const double gauss_only =
      max_deviation(engine::track::periodic_gaussian(c.s, jitter, c.period, 7.5), base);
  EXPECT_GT(with_median, 2.0 * gauss_only);
}

TEST(ApexSpikes, FilterKeepsRampsAndIntegral) {
  // A corner entry ramp 0 -> 0.02 1/m over 120 m and back: median and Gaussian keep a linear
  // ramp, and the Gaussian alone keeps the integral (the heading change).
  const std::size_t n = 400;
  std::vector<double> s(n), k(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    s[i] = 5.0 * static_cast<double>(i);
    const double d = std::abs(s[i] - 1000.0);
    k[i] = d < 300.0 ? 0.02 * std::min(1.0, (300.0 - d) / 120.0) : 0.0;
  }
  const auto med = engine::track::periodic_median(k, 1);
  const auto g = engine::track::periodic_gaussian(s, k, 2000.0, 7.5);
  double sum_k = 0.0, sum_g = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_NEAR(med[i], k[i], 1e-15);
    sum_k += k[i];
    sum_g += g[i];
    const double d = std::abs(s[i] - 1000.0);
    if (std::abs(d - 240.0) < 10.0) {
      EXPECT_NEAR(g[i], k[i], 1e-9);  // mid-ramp: linear kept
    }
  }
  EXPECT_NEAR(sum_g, sum_k, 1e-12);
}

std::vector<double> read_public_line(const std::string& name, std::vector<double>& y) {
  const std::string path = std::string(PITWALL_SHARED_DIR) + "/tracks/racelines/" + name;
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const auto line = engine::track::parse_raceline_csv(text.str(), path);
  y = line.y_m;
  return line.x_m;
}

// Second differences of the curvature samples: a spike one to three points wide makes them
// large; a smooth corner, even a tight chicane, keeps them small.
std::vector<double> second_differences(const std::vector<double>& k) {
  std::vector<double> d(k.size());
  for (std::size_t i = 0; i < k.size(); ++i) {
    const double prev = k[(i + k.size() - 1) % k.size()], next = k[(i + 1) % k.size()];
    d[i] = std::abs(k[i] - 0.5 * (prev + next));
  }
  return d;
}

double rms(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x * x;
  return std::sqrt(sum / static_cast<double>(v.size()));
}

TEST(ApexSpikes, PublicRacelinesHaveSpikesAndSmoothingRemovesThem) {
  for (const char* name : {"Sakhir.csv", "Spa.csv"}) {
    std::vector<double> y;
    const auto x = read_public_line(name, y);
    const auto arc = engine::track::closed_arc_length(x, y);
    const auto raw = second_differences(engine::track::menger_curvature_closed(x, y));
    const auto smooth =
        second_differences(engine::track::smoothed_curvature(x, y, arc.s_m, arc.length_m, {}));
    const double raw_max = *std::max_element(raw.begin(), raw.end());
    const double smooth_max = *std::max_element(smooth.begin(), smooth.end());
    // Raw: apex spikes of 0.005-0.010 1/m above their neighbours (Sakhir T1, Spa La Source).
    EXPECT_GT(raw_max, 0.0045) << name;
    // Smoothed: what is left is the Bus Stop chicane's genuine sign change (Spa, 0.0027).
    EXPECT_LT(smooth_max, 0.003) << name;
    EXPECT_LT(smooth_max, raw_max / 3.5) << name;
    EXPECT_LT(rms(smooth), rms(raw) / 2.5) << name << " rms " << rms(smooth) << " vs " << rms(raw);
  }
}

}  // namespace
}  // namespace pitwall
