// The shrinking-horizon MPC (Problem 3) and the race simulator (Fig. 14), on analytic maps.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/model/error.hpp"
#include "engine/race/race_simulator.hpp"
#include "race_fixtures.hpp"
#include "tests/support/input_error.hpp"

namespace pitwall::engine {
namespace {

using test::kH;
using test::kNominalFuel;
using test::QuadraticModel;

RaceSetup setup(bool pit_maps = true, bool correction = true) {
  auto normal = std::make_shared<QuadraticModel>();
  normal->lower_correction = correction;
  RaceSetup s;
  s.laps = 57;
  s.maps.normal = normal;
  if (pit_maps) {
    // Through the pit lane: slower, less fuel burnt, the battery recharged at constant speed
    // (Appendix A, §VI-E). The out-lap map has the kink: other pieces than a normal lap.
    auto in = std::make_shared<QuadraticModel>();
    in->t0 = 110.0;
    in->c_f = 0.9 * kNominalFuel;
    in->c_b = 1.0e6;
    auto out = std::make_shared<QuadraticModel>();
    out->t0 = 105.0;
    out->c_f = 1.2 * kNominalFuel;
    out->c_b = 0.5e6;
    out->kink = true;
    out->k_f = 1.15 * kNominalFuel;
    s.maps.in_lap = in;
    s.maps.out_lap = out;
  }
  s.fuel_load_kg = 100.0;
  s.car_mass_kg = 752.0;
  s.h_lhv_j_per_kg = kH;
  return s;
}

using testing::field_of;

TEST(Mpc, WithoutDisturbancesReproducesTheOpenLoopPlan) {
  const RaceSetup s = setup();
  const SimulationResult r = simulate_race(s, {});
  ASSERT_TRUE(r.completed) << r.failure;
  ASSERT_TRUE(r.non_causal_solution.ok());
  for (int i = 0; i < 57; ++i) {
    EXPECT_EQ(r.steps[i].status, RaceStatus::kOptimal) << "lap " << i + 1;
    EXPECT_NEAR(r.mpc.laps[i].fuel_j, r.non_causal.laps[i].fuel_j, 1e3) << "lap " << i + 1;
    EXPECT_NEAR(r.mpc.laps[i].battery_delta_j, r.non_causal.laps[i].battery_delta_j, 1e3)
        << "lap " << i + 1;
  }
  EXPECT_NEAR(r.race_time_difference_s, 0.0, 1e-6);
  EXPECT_NEAR(r.comparison.total_s, 0.0, 1e-6);
  // Shifted warm starts: after the first update, Ipopt needs only a few iterations.
  int most = 0;
  for (int i = 1; i < 57; ++i) most = std::max(most, r.steps[i].iterations);
  EXPECT_LE(most, 10);
}

TEST(Mpc, AfterAForcedAllocationReturnsToAFeasiblePlan) {
  const RaceSetup s = setup();
  SimulationScenario sc;
  // An overtake in laps 45-46: more fuel and battery than planned (§VI-E).
  sc.overrides = {{45, 1.1 * kNominalFuel, -0.35e6}, {46, 1.1 * kNominalFuel, -0.35e6}};
  const SimulationResult r = simulate_race(s, sc);
  ASSERT_TRUE(r.completed) << r.failure;
  EXPECT_TRUE(r.steps[44].overridden && r.steps[45].overridden);
  EXPECT_DOUBLE_EQ(r.mpc.laps[44].battery_delta_j, -0.35e6);
  for (int i = 46; i < 57; ++i) EXPECT_EQ(r.steps[i].status, RaceStatus::kOptimal) << i + 1;
  // The remaining plan is feasible: fuel within the load, battery within the window.
  EXPECT_LE(r.mpc.final_fuel_used_j, s.fuel_load_kg * kH + 1.0);
  EXPECT_GE(r.mpc.final_battery_j, -1.0);
  for (const PlanLap& l : r.mpc.laps) {
    EXPECT_GE(l.battery_j, -1.0);
    EXPECT_LE(l.battery_j, 4e6 + 1.0);
  }
  // The MPC used less fuel than planned after the overtake to make up for it.
  EXPECT_LT(r.mpc.laps[50].fuel_j, r.steps[43].mpc.fuel_j);
  // Knowing the overtake in advance is worth something, but not much (the paper: ~0.1 s).
  EXPECT_GE(r.race_time_difference_s, -1e-6);
  EXPECT_LT(r.race_time_difference_s, 1.0);
}

TEST(Mpc, Figure14ScenarioPitStopsAndAnOvertake) {
  const RaceSetup s = setup();
  SimulationScenario sc;
  sc.pit_stops = {{10}, {35}};
  sc.overrides = {{45, 1.1 * kNominalFuel, -0.35e6}, {46, 1.1 * kNominalFuel, -0.35e6}};
  const SimulationResult r = simulate_race(s, sc);
  ASSERT_TRUE(r.completed) << r.failure;
  EXPECT_EQ(r.mpc.laps[9].kind, LapKind::kInLap);
  EXPECT_EQ(r.mpc.laps[10].kind, LapKind::kOutLap);
  EXPECT_EQ(r.non_causal.laps[35].kind, LapKind::kOutLap);
  // In the in-lap less fuel, in the out-lap more (§VI-E); the pit lane recharges the battery.
  EXPECT_LT(r.mpc.laps[9].fuel_j, r.mpc.laps[8].fuel_j);
  EXPECT_GT(r.mpc.laps[10].fuel_j, r.mpc.laps[11].fuel_j);
  EXPECT_GT(r.mpc.laps[9].battery_delta_j, r.mpc.laps[8].battery_delta_j);
  // The non-causal plan empties the battery before each stop to make room for the pit-lane
  // recharge; the MPC learns of the stop at the in-lap and cannot (§VI-E). The convex maps
  // make the non-causal plan the global optimum, so it is never slower; the gap (1.45 s here,
  // ~0.1 s in the paper) depends on how much the pit lane recharges.
  EXPECT_GE(r.race_time_difference_s, -1e-6);
  EXPECT_LT(r.race_time_difference_s, 2.0);
  EXPECT_LT(r.non_causal.laps[8].battery_j, r.mpc.laps[8].battery_j);
  EXPECT_EQ(r.comparison.lap_time_diff_s.size(), 57u);
}

TEST(Mpc, UpdateAppliesKnownEventsFromLapK) {
  const RaceSetup s = setup();
  RaceEvents known;
  known.pit_stops = {{12}};
  known.forced = {{5, {}, -1e6}, {14, {}, -0.5e6}};  // lap 5 is history at lap 10
  const MpcUpdate u = mpc_update(s, known, {10, 9 * 77e6, 3.2e6});
  ASSERT_TRUE(u.solution.ok()) << u.solution.reason;
  ASSERT_EQ(u.solution.plan.laps.size(), 48u);
  EXPECT_EQ(u.solution.plan.laps.front().lap, 10);
  EXPECT_EQ(u.solution.plan.laps[2].kind, LapKind::kInLap);
  EXPECT_EQ(u.solution.plan.laps[3].kind, LapKind::kOutLap);
  EXPECT_DOUBLE_EQ(u.solution.plan.laps[4].battery_delta_j, -0.5e6);
  EXPECT_DOUBLE_EQ(u.allocation.fuel_j, u.solution.plan.laps.front().fuel_j);
  EXPECT_NEAR(u.solution.plan.laps.front().mass_kg, 752.0 + 100.0 - 9 * 77e6 / kH, 1e-9);
}

// Overtake laps (2026) are a lap kind of their own: on the overtake map, announced at the start
// of their first lap. The MPC learns of them then and re-plans; the non-causal plan knew.
TEST(Mpc, OvertakeLapsUseTheOvertakeMapFromTheirAnnouncement) {
  RaceSetup s = setup();
  // Faster for its battery energy (the Overtake curve lets the lap deploy where it pays most)
  // and charging more cheaply (the recharge bonus): a map whose optimum sits at more discharge.
  auto ot = std::make_shared<QuadraticModel>();
  ot->t0 = 91.7;
  ot->c_b = -3.5e6;
  s.maps.overtake = ot;
  SimulationScenario sc;
  sc.overtakes = {{40, 41}};
  const SimulationResult r = simulate_race(s, sc);
  ASSERT_TRUE(r.completed) << r.failure;
  for (int lap = 1; lap <= 57; ++lap) {
    const LapKind want = lap == 40 || lap == 41 ? LapKind::kOvertake : LapKind::kNormal;
    EXPECT_EQ(r.non_causal.laps[lap - 1].kind, want) << "lap " << lap;
    EXPECT_EQ(r.mpc.laps[lap - 1].kind, want) << "lap " << lap;
  }
  // The overtake laps' times are the overtake map's.
  const PlanLap& l = r.mpc.laps[39];
  EXPECT_DOUBLE_EQ(l.lap_time_s,
                   ot->lap_time_s({l.fuel_j, l.battery_delta_j, l.mass_kg, l.battery_j}));
  // Before lap 40 the MPC did not know: its plans up to lap 39 had no Overtake lap, the update
  // at lap 40 has.
  const RaceEvents before{{}, {}, {}, {}};
  const MpcUpdate u39 =
      mpc_update(s, before, {39, r.mpc.laps[38].fuel_used_j, r.mpc.laps[38].battery_j});
  ASSERT_TRUE(u39.solution.ok());
  EXPECT_EQ(u39.solution.plan.laps[1].kind, LapKind::kNormal);
  // The non-causal plan, knowing, saves battery energy for them: it is not slower.
  EXPECT_GE(r.race_time_difference_s, -1e-6);
  EXPECT_LT(r.non_causal.laps[39].battery_delta_j, r.non_causal.laps[30].battery_delta_j);
}

TEST(Mpc, BadEventsAndMeasurementsNameTheField) {
  const RaceSetup s = setup();
  auto update = [&](RaceEvents e, MpcMeasurement m = {1, 0.0, 4e6}) {
    return field_of([&] { mpc_update(s, e, m); });
  };
  EXPECT_EQ(update({{{57}}, {}, {}, {}}), "events.pit_stops[0].in_lap");  // no out-lap
  EXPECT_EQ(update({{{0}}, {}, {}, {}}), "events.pit_stops[0].in_lap");
  EXPECT_EQ(update({{{10}, {11}}, {}, {}, {}}), "events.pit_stops[1].in_lap");  // overlap
  EXPECT_EQ(update({{{10}}, {{11, 12}}, {}, {}}), "events.safety_cars[0]");     // overlap
  EXPECT_EQ(update({{}, {{20, 19}}, {}, {}}), "events.safety_cars[0].last_lap");
  EXPECT_EQ(update({{}, {}, {{58, {}, -1e6}}, {}}), "events.forced[0].lap");
  EXPECT_EQ(update({{}, {}, {{3, {}, -1e6}, {3, 70e6, {}}}, {}}), "events.forced[1].lap");
  EXPECT_EQ(update({{}, {}, {{3, {}, {}}}, {}}), "events.forced[0]");
  EXPECT_EQ(update({{}, {}, {{3, {}, -5e6}}, {}}), "events.forced[0].battery_delta_j");
  EXPECT_EQ(update({{}, {{5, 6}}, {}, {}}), "maps.safety_car");            // no safety-car map
  EXPECT_EQ(update({{}, {}, {}, {{5, 6}}}), "maps.overtake");              // no overtake map
  EXPECT_EQ(update({{{10}}, {}, {}, {{11, 11}}}), "events.overtakes[0]");  // the out-lap
  EXPECT_EQ(update({{}, {}, {}, {{9, 8}}}), "events.overtakes[0].last_lap");
  EXPECT_EQ(update({}, {1, 0.0, 4.2e6}), "measured.battery_j");
  EXPECT_EQ(update({}, {1, 0.0, -1.0}), "measured.battery_j");
  EXPECT_EQ(update({}, {0, 0.0, 4e6}), "measured.lap");
  EXPECT_EQ(update({}, {3, 101 * kH, 4e6}), "measured.fuel_used_j");
  const RaceSetup no_pit_maps = setup(false);
  EXPECT_EQ(field_of([&] {
              mpc_update(no_pit_maps, {{{10}}, {}, {}, {}}, {1, 0.0, 4e6});
            }),
            "maps.in_lap");
  EXPECT_EQ(field_of([&] {
              simulate_race(s, {{{56}, {57}}, {}, {}, {}});
            }),
            "scenario.pit_stops[1].in_lap");
}

TEST(Mpc, PlantLapTimesAreWhatTheSimulatorReports) {
  const RaceSetup s = setup(false, false);
  int calls = 0;
  const Plant slow = [&](const PlantLap& lap) {
    ++calls;
    PlantResult r = map_plant(lap);
    r.lap_time_s += 1.0;
    return r;
  };
  const SimulationResult r = simulate_race(s, {}, slow);
  ASSERT_TRUE(r.completed) << r.failure;
  EXPECT_EQ(calls, 57 * 3);  // the closed loop, its replay, and the non-causal plan
  const SimulationResult ref = simulate_race(s, {});
  EXPECT_NEAR(r.mpc.race_time_s, ref.mpc.race_time_s + 57.0, 1e-6);
  EXPECT_NEAR(r.non_causal.race_time_s, ref.non_causal.race_time_s + 57.0, 1e-6);
}

}  // namespace
}  // namespace pitwall::engine
