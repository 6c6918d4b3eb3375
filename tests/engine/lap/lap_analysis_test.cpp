// Reading a solved lap (engine/analysis/lap_analysis.hpp): corner and braking zones, lift and
// coast and the corners, on hand-made trajectories whose answers are known.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/analysis/lap_analysis.hpp"

namespace pitwall::engine {
namespace {

// A 100 m lap sampled every 1 m: straight but for a 50 m-radius corner at 60..69 m; engine on
// everywhere.
struct Lap {
  Track track;
  LapTrajectory tr;
};

Lap straight_with_a_corner() {
  Lap l;
  const std::size_t n = 100;
  l.track.name = "test";
  l.track.length_m = 100.0;
  l.track.step_m = 1.0;
  l.track.curvature_per_m.assign(n, 0.0);
  for (std::size_t i = 60; i < 70; ++i) l.track.curvature_per_m[i] = 1.0 / 50.0;
  l.track.slope_rad.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) l.track.s_m.push_back(static_cast<double>(i));
  l.tr.s_m = l.track.s_m;
  l.tr.v_mps.assign(n, 80.0);
  l.tr.p_e_w.assign(n, 400e3);
  l.tr.p_brake_front_w.assign(n, 0.0);
  l.tr.p_brake_rear_w.assign(n, 0.0);
  return l;
}

std::size_t count(const std::vector<bool>& m) {
  std::size_t c = 0;
  for (bool b : m) c += b ? 1 : 0;
  return c;
}

TEST(LapAnalysis, CornersAndBrakingZonesJoinAcrossShortGaps) {
  Lap l = straight_with_a_corner();
  // Braking at 45..49 m: a 10 m gap to the corner is closed, a 30 m gap to braking at 10..14 m
  // is not.
  for (std::size_t i = 45; i < 50; ++i) l.tr.p_brake_front_w[i] = 200e3;
  for (std::size_t i = 10; i < 15; ++i) l.tr.p_brake_rear_w[i] = 50e3;
  const std::vector<bool> m = corner_or_braking_mask(l.track, l.tr);
  for (std::size_t i = 45; i < 70; ++i) EXPECT_TRUE(m[i]) << i;
  EXPECT_FALSE(m[30]);
  EXPECT_FALSE(m[44]);
  EXPECT_EQ(count(m), 25u + 5u);
  // Braking below 1 kW is round-off, not braking.
  Lap quiet = straight_with_a_corner();
  quiet.tr.p_brake_front_w[10] = 500.0;
  EXPECT_FALSE(corner_or_braking_mask(quiet.track, quiet.tr)[10]);
  EXPECT_TRUE(m[10]);
}

TEST(LapAnalysis, LiftAndCoastIsEngineOffWithoutBrakesOutsideTheZones) {
  Lap l = straight_with_a_corner();
  EXPECT_DOUBLE_EQ(lift_and_coast_m(l.track, l.tr), 0.0);
  // Engine off on 30..39 m (a lift on the straight) and 60..64 m (inside the corner: not counted),
  // and on 40..41 m with the brakes on (braking, not coasting; its zone reaches the corner).
  for (std::size_t i = 30; i < 40; ++i) l.tr.p_e_w[i] = -5e3;
  for (std::size_t i = 60; i < 65; ++i) l.tr.p_e_w[i] = 0.0;
  for (std::size_t i = 40; i < 42; ++i) {
    l.tr.p_e_w[i] = 0.0;
    l.tr.p_brake_front_w[i] = 100e3;
  }
  EXPECT_DOUBLE_EQ(lift_and_coast_m(l.track, l.tr), 10.0);
  const std::vector<bool> coast = lift_and_coast_mask(l.track, l.tr);
  EXPECT_EQ(count(coast), 10u);
  const std::vector<bool> corner = corner_or_braking_mask(l.track, l.tr);
  for (std::size_t i = 0; i < coast.size(); ++i)
    EXPECT_EQ(coast[i], is_lift_and_coast(l.tr, corner, i)) << i;
  // The last node stands for the path to s = S.
  l.tr.p_e_w[99] = 0.0;
  EXPECT_DOUBLE_EQ(lift_and_coast_m(l.track, l.tr), 11.0);
}

TEST(LapAnalysis, CornersAreProminentSpeedMinimaAtTheirLastNode) {
  Lap l = straight_with_a_corner();
  EXPECT_TRUE(lap_corners(l.tr).empty());  // constant speed: no corner
  for (std::size_t i = 50; i < 80; ++i) {
    const double d = std::abs(static_cast<double>(i) - 64.5);
    l.tr.v_mps[i] = std::max(40.0, 80.0 - 4.0 * (15.0 - d));
  }
  // A 1 m/s dip on the straight is not a corner.
  l.tr.v_mps[20] = 79.0;
  const auto corners = lap_corners(l.tr);
  ASSERT_EQ(corners.size(), 1u);
  EXPECT_DOUBLE_EQ(corners[0].v_mps, 40.0);
  // The flat bottom at 40 m/s runs over 60..69 m; the corner is reported where it ends.
  EXPECT_DOUBLE_EQ(corners[0].s_m, 69.0);
}

}  // namespace
}  // namespace pitwall::engine
