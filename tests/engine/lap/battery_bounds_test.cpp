// The range of E_b,init in which a nominal lap's battery path stays inside the window
// (engine/lap/battery_bounds.hpp), on a hand-made trajectory.
#include "engine/lap/battery_bounds.hpp"

#include <gtest/gtest.h>

namespace pitwall {
namespace {

TEST(BatteryBounds, RangeKeepsEveryNodeAndTheLapEndInTheWindow) {
  engine::LapSolution s;
  // Solved from E_b,init = 2 MJ: dips 0.5 MJ below the start, rises 0.5 MJ above it, and ends
  // 0.4 MJ up (Delta E_b).
  s.trajectory.e_b_j = {2.0e6, 1.5e6, 2.5e6, 2.2e6};
  s.energy.battery_delta_j = 0.4e6;
  const auto r = engine::inactive_battery_bounds_range(s, 4e6);
  EXPECT_DOUBLE_EQ(r.lo_j, 0.5e6);  // from here the dip touches 0
  EXPECT_DOUBLE_EQ(r.hi_j, 3.5e6);  // from here the peak touches 4 MJ
  EXPECT_TRUE(r.contains(0.5e6) && r.contains(3.5e6) && r.contains(2e6));
  EXPECT_FALSE(r.contains(0.4e6) || r.contains(3.6e6));
  // The end of the lap counts although it is not a node of the trajectory.
  s.energy.battery_delta_j = 0.8e6;
  EXPECT_DOUBLE_EQ(engine::inactive_battery_bounds_range(s, 4e6).hi_j, 3.2e6);
  // A path wider than the window fits from nowhere; no trajectory, no range.
  s.trajectory.e_b_j = {2.0e6, -1.0e6, 4.5e6};
  EXPECT_GT(engine::inactive_battery_bounds_range(s, 4e6).lo_j,
            engine::inactive_battery_bounds_range(s, 4e6).hi_j);
  EXPECT_FALSE(engine::inactive_battery_bounds_range(engine::LapSolution{}, 4e6).contains(2e6));
}

}  // namespace
}  // namespace pitwall
