// Alignment of a measured lap with the racing line (alignment.hpp): a lap sampled like the timing
// feed (4 Hz in time, 1 km/h rounding, a distance 0.3 % longer than the line's arc length,
// starting at a known point of the loop) is placed back where it was driven.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/ident/alignment.hpp"
#include "engine/qss/qss.hpp"
#include "tests/engine/ident/ident_fixtures.hpp"

namespace pitwall::alignment_test {
namespace {

using engine::ident::AlignmentResult;
using engine::ident::MeasuredLap;
using ident_fixtures::FeedDegradation;
using ident_fixtures::LapProfile;

constexpr double kMassKg = 754.0;
constexpr double kFeedScale = 1.003;  // the feed's lap is 0.3 % longer than the line

struct Reference {
  engine::Track track;
  LapProfile profile;
};

LapProfile qss_profile(const engine::Track& track, const engine::Car& car) {
  engine::QssOptions q;
  q.mass_kg = kMassKg;
  const engine::QssResult r =
      engine::simulate_qss(track, car, ident_fixtures::rules_2014_2021(), q);
  return {track.length_m, r.lap_time_s, track.s_m, r.t_s, r.v_mps};
}

const Reference& reference() {
  static const Reference ref = [] {
    Reference r;
    r.track = ident_fixtures::sakhir(5.0);
    r.profile = qss_profile(r.track, ident_fixtures::public_car());
    return r;
  }();
  return ref;
}

AlignmentResult align(const MeasuredLap& lap) {
  const Reference& ref = reference();
  return engine::ident::align_to_reference(lap, ref.track.length_m, ref.track.s_m,
                                           ref.profile.v_mps, 400.0);
}

MeasuredLap feed(const LapProfile& profile, double start_on_line_m, unsigned seed = 7) {
  FeedDegradation d;
  d.start_on_line_m = start_on_line_m;
  d.distance_scale = kFeedScale;
  d.sample_period_s = 0.25;
  d.time_jitter_s = 0.04;
  d.seed = seed;
  return ident_fixtures::feed_lap(profile, d);
}

TEST(Alignment, RecoversAPositiveShiftAndTheScale) {
  const MeasuredLap lap = feed(reference().profile, 37.5);
  ASSERT_GT(lap.speed_mps.size(), 300u);  // ~4 Hz over a ~90 s lap
  const AlignmentResult a = align(lap);
  // The scale is the ratio of the two lengths, by definition exact.
  EXPECT_DOUBLE_EQ(a.distance_scale, reference().track.length_m / lap.measured_length_m);
  EXPECT_NEAR(a.distance_scale, 1.0 / kFeedScale, 1e-12);
  EXPECT_NEAR(a.shift_m, 37.5, 1.0);
  EXPECT_GT(a.correlation, 0.99);
}

TEST(Alignment, RecoversANegativeShift) {
  const double length = reference().track.length_m;
  // The lap starts 52.3 m before the line's s = 0: the shift is -52.3 m (wrapped).
  const MeasuredLap lap = feed(reference().profile, length - 52.3);
  const AlignmentResult a = align(lap);
  EXPECT_NEAR(a.shift_m, -52.3, 1.0);
  EXPECT_GT(a.correlation, 0.99);
}

TEST(Alignment, ShiftIsFoundAtSubMetreResolutionBetweenGridPoints) {
  // The 1 m grid plus the parabola: a shift half-way between grid points is not rounded.
  for (const double shift : {12.5, -140.25, 301.75}) {
    const double length = reference().track.length_m;
    const MeasuredLap lap = feed(reference().profile, shift >= 0.0 ? shift : length + shift,
                                 static_cast<unsigned>(shift * 100.0 + 1e4));
    const AlignmentResult a = align(lap);
    EXPECT_NEAR(a.shift_m, shift, 1.0) << "shift " << shift;
  }
}

TEST(Alignment, ADifferentCarAlignsAtTheSameShift) {
  // The reference is the start car's lap; the measured car has 15 % more lateral grip and 10 %
  // less drag. Its corners sit at the same places, so the shift is still found.
  engine::Car other = ident_fixtures::public_car();
  other.lateral.constant_n *= 1.15;
  other.lateral.quadratic_n_s2_per_m2 *= 1.15;
  other.cd0_kg_per_m *= 0.9;
  const LapProfile profile = qss_profile(reference().track, other);
  ASSERT_LT(profile.lap_time_s, reference().profile.lap_time_s - 1.0);
  const MeasuredLap lap = feed(profile, 37.5);
  const AlignmentResult a = align(lap);
  EXPECT_NEAR(a.shift_m, 37.5, 2.0);
  EXPECT_GT(a.correlation, 0.95);
}

TEST(Alignment, PositionsOnLineApplyScaleAndShiftModuloTheLength) {
  const double length = reference().track.length_m;
  const MeasuredLap lap = feed(reference().profile, 37.5);
  const AlignmentResult a{1.0 / kFeedScale, 37.5, 1.0};
  const std::vector<double> s = engine::ident::positions_on_line(lap, a, length);
  ASSERT_EQ(s.size(), lap.distance_m.size());
  for (std::size_t j = 0; j < s.size(); ++j) {
    EXPECT_GE(s[j], 0.0);
    EXPECT_LT(s[j], length);
    EXPECT_NEAR(
        ident_fixtures::wrapped_difference(s[j], lap.distance_m[j] / kFeedScale + 37.5, length),
        0.0, 1e-6);
  }
  // The samples' speed read back from the reference at their places is the measured speed
  // (within the 1 km/h rounding and the interpolation).
  double worst = 0.0;
  for (std::size_t j = 0; j < s.size(); ++j)
    worst = std::max(worst,
                     std::abs(engine::ident::periodic_interpolate(
                                  reference().track.s_m, reference().profile.v_mps, length, s[j]) -
                              lap.speed_mps[j]));
  EXPECT_LT(worst, 0.5 / 3.6 + 0.05);
}

TEST(Alignment, PeriodicInterpolationClosesTheLoop) {
  const std::vector<double> s{0.0, 10.0, 20.0};
  const std::vector<double> y{1.0, 3.0, 5.0};
  EXPECT_DOUBLE_EQ(engine::ident::periodic_interpolate(s, y, 30.0, 5.0), 2.0);
  // From the last sample (20 m, 5) back to the first at 30 m (1).
  EXPECT_DOUBLE_EQ(engine::ident::periodic_interpolate(s, y, 30.0, 25.0), 3.0);
  EXPECT_DOUBLE_EQ(engine::ident::periodic_interpolate(s, y, 30.0, 35.0), 2.0);
  EXPECT_DOUBLE_EQ(engine::ident::periodic_interpolate(s, y, 30.0, -5.0), 3.0);
}

}  // namespace
}  // namespace pitwall::alignment_test
