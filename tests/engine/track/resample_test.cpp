// Resampling keeps the loop length and the heading change; segment descriptions sample to the
// curvature they describe at any step.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/model/error.hpp"
#include "engine/track/line_track.hpp"
#include "engine/track/raceline.hpp"
#include "engine/track/resample.hpp"
#include "engine/track/segments.hpp"
#include "track_test_util.hpp"

namespace pitwall {
namespace {

using engine::track::LineTrackOptions;
using engine::track::PeriodicPiecewiseLinear;
using engine::track::Segment;
using engine::track::SegmentDescription;
using engine::track::SegmentKind;

double polyline_length(const std::vector<double>& x, const std::vector<double>& y) {
  return engine::track::closed_arc_length(x, y).length_m;
}

TEST(Resample, KeepsLoopLength) {
  const double radius = 150.0;
  const std::size_t n = 190;  // ~4.96 m apart
  const auto line = test::circle_line(radius, n);
  // The polygon's exact perimeter.
  const double perimeter =
      2.0 * static_cast<double>(n) * radius * std::sin(std::numbers::pi / static_cast<double>(n));
  EXPECT_NEAR(polyline_length(line.x_m, line.y_m), perimeter, 1e-9);
  for (const double step : {0.5, 1.0, 2.0, 3.7, 5.0, 10.0}) {
    LineTrackOptions options;
    options.step_m = step;
    const auto track = engine::track::track_from_line(line, "circle", options);
    EXPECT_NEAR(track.length_m, perimeter, 1e-9) << "step " << step;
    EXPECT_NEAR(track.step_m * static_cast<double>(track.size()), track.length_m, 1e-9);
    EXPECT_NEAR(track.step_m, step, 0.5 * step / static_cast<double>(track.size()) + 1e-12);
    EXPECT_EQ(track.s_m.front(), 0.0);
    EXPECT_NEAR(track.s_m.back(), track.length_m - track.step_m, 1e-9);
    // The samples' heading change is the line's: curvature 1/R over the polygon's perimeter
    // (one full turn less the polygon's (h / R)^2 / 24 shortfall), at every step.
    double heading = 0.0;
    for (double k : track.curvature_per_m) heading += k * track.step_m;
    EXPECT_NEAR(heading, perimeter / radius, 1e-9) << "step " << step;
    EXPECT_NEAR(heading, 2.0 * std::numbers::pi, 3e-4) << "step " << step;

    // The resampled points trace a polyline of almost the same length: its chords cut the
    // original vertices, a relative loss of about (h / R)^2 / 24 for the larger of the two
    // spacings h (bound with a factor 2 margin).
    const auto pts = engine::track::resample_closed_polyline(line.x_m, line.y_m, step);
    const double resampled = polyline_length(pts.x_m, pts.y_m);
    const double h = std::max(step, perimeter / static_cast<double>(n));
    EXPECT_LE(resampled, perimeter + 1e-9);
    EXPECT_GT(resampled, perimeter * (1.0 - h * h / (12.0 * radius * radius))) << "step " << step;
  }
}

TEST(Resample, PublicLineLengthIsKeptAtAnyStep) {
  const auto line = test::stadium_line(500.0, 60.0, 5.0);
  const double length = polyline_length(line.x_m, line.y_m);
  for (const double step : {1.0, 2.0, 5.0, 7.5}) {
    LineTrackOptions options;
    options.step_m = step;
    EXPECT_NEAR(engine::track::track_from_line(line, "s", options).length_m, length, 1e-9);
  }
}

TEST(PiecewiseLinear, IntegralAndCellMeans) {
  // Pieces: [0, 10) from 1 to 3; [10, 30) constant 2; period 30; jumps at 10 and 30.
  const PeriodicPiecewiseLinear f({0.0, 10.0}, {1.0, 2.0}, {3.0, 2.0}, 30.0);
  EXPECT_DOUBLE_EQ(f.integral(10.0), 20.0);
  EXPECT_DOUBLE_EQ(f.integral(30.0), 60.0);
  EXPECT_DOUBLE_EQ(f.integral(35.0), 60.0 + 1.0 * 5.0 + 0.1 * 25.0);
  EXPECT_DOUBLE_EQ(f.value(5.0), 2.0);
  EXPECT_DOUBLE_EQ(f.value(-25.0), 2.0);
  double total = 0.0;
  for (double m : f.cell_means(7)) total += m * 30.0 / 7.0;
  EXPECT_NEAR(total, 60.0, 1e-12);
}

SegmentDescription example_description() {
  SegmentDescription d;
  d.name = "example";
  const double r = 50.0;
  d.segments = {{SegmentKind::kStraight, 400.0, 0.0, 0.0, 0.0},
                {SegmentKind::kClothoid, 30.0, 0.0, 1.0 / r, 0.0},
                {SegmentKind::kArc, 100.0, 1.0 / r, 1.0 / r, 0.02},
                {SegmentKind::kClothoid, 30.0, 1.0 / r, 0.0, 0.0},
                {SegmentKind::kStraight, 250.0, 0.0, 0.0, -0.01},
                {SegmentKind::kArc, 3.0, -0.1, -0.1, 0.0}};  // shorter than most steps
  return d;
}

TEST(Segments, SampleToLengthAndHeadingAtAnyStep) {
  const auto d = example_description();
  const double heading = 30.0 * 0.5 / 50.0 * 2.0 + 100.0 / 50.0 - 0.3;
  for (const double step : {0.5, 1.0, 2.0, 5.0, 10.0}) {
    const auto t = engine::track::sample_segments(d, step, "example", "step_m");
    EXPECT_NEAR(t.length_m, 813.0, 1e-9);
    double sum = 0.0, climb = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      sum += t.curvature_per_m[i] * t.step_m;
      climb += t.slope_rad[i] * t.step_m;
    }
    EXPECT_NEAR(sum, heading, 1e-9) << "step " << step;
    EXPECT_NEAR(climb, 100.0 * 0.02 - 250.0 * 0.01, 1e-9) << "step " << step;
  }
  // Mid-arc samples carry 1/R exactly; mid-straight samples 0.
  const auto t = engine::track::sample_segments(d, 1.0, "example", "step_m");
  EXPECT_NEAR(t.curvature_per_m[480], 1.0 / 50.0, 1e-12);
  EXPECT_EQ(t.curvature_per_m[200], 0.0);
  EXPECT_NEAR(t.curvature_per_m[415], 0.5 / 50.0, 1e-12);  // mid-clothoid
}

TEST(Segments, InvalidDescriptionsAreRejectedWithTheirField) {
  const auto expect_error = [](SegmentDescription d, const std::string& needle) {
    try {
      engine::track::sample_segments(d, 5.0, "x.json", "step_m");
      ADD_FAILURE() << "accepted, expected an error naming " << needle;
    } catch (const engine::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  auto d = example_description();
  d.segments[2].length_m = -1.0;
  expect_error(d, "x.json: segments/2/length_m");
  d = example_description();
  d.segments[1].curvature_end_per_m = 0.5;
  expect_error(d, "x.json: segments/1/curvature_end_per_m");
  d = example_description();
  d.segments[0].curvature_start_per_m = 0.01;
  expect_error(d, "x.json: segments/0");
  d = example_description();
  d.pit_entry_m = 100.0;
  expect_error(d, "x.json: pit_exit_m");
  d.pit_exit_m = 900.0;
  expect_error(d, "x.json: pit_exit_m");
  d.pit_entry_m = 2000.0;
  d.pit_exit_m = 50.0;
  expect_error(d, "x.json: pit_entry_m");
  try {
    engine::track::sample_segments(example_description(), 0.0, "x.json", "--step-m");
    ADD_FAILURE() << "accepted step 0";
  } catch (const engine::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--step-m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pitwall
