// The heuristic of eq. (69) and the comparison quantities (66)-(68).
#include <gtest/gtest.h>

#include "engine/model/error.hpp"
#include "engine/race/race_plan.hpp"
#include "engine/race/race_solver.hpp"
#include "race_fixtures.hpp"

namespace pitwall::engine {
namespace {

TEST(Heuristic, UsesExactlyTheFuelAndBatteryEnergyAvailable) {
  auto q = std::make_shared<test::QuadraticModel>();
  const RaceProblem p = test::quadratic_problem(q, 57, 100.0);
  const RacePlan h = heuristic_plan(p);
  ASSERT_EQ(h.laps.size(), 57u);
  for (const PlanLap& l : h.laps) {
    EXPECT_DOUBLE_EQ(l.fuel_j, 100.0 * test::kH / 57);  // (69) m_f H / N
    EXPECT_DOUBLE_EQ(l.battery_delta_j, -4e6 / 57);     // (69) the full 4 MJ over N laps
  }
  EXPECT_NEAR(h.final_fuel_used_j, 100.0 * test::kH, 1e-3);
  EXPECT_NEAR(h.fuel_left_kg, 0.0, 1e-9);
  EXPECT_NEAR(h.final_battery_j, 0.0, 1e-6);
  EXPECT_TRUE(h.warnings.empty()) << h.warnings.front();
  // Lap times are the map's at the propagated states.
  EXPECT_DOUBLE_EQ(h.laps[10].lap_time_s,
                   q->lap_time_s({h.laps[10].fuel_j, h.laps[10].battery_delta_j, h.laps[10].mass_kg,
                                  h.laps[10].battery_j}));
}

TEST(Heuristic, KeepsForcedAllocationsAndSpreadsTheRest) {
  auto q = std::make_shared<test::QuadraticModel>();
  RaceProblem p = test::quadratic_problem(q, 10, 18.0);
  p.final_fuel_min_kg = 1.0;
  p.initial_battery_j = 3e6;
  p.final_battery_min_j = 0.5e6;
  p.laps[3].fixed_battery_delta_j = -1e6;
  p.laps[4].fixed_fuel_j = 70e6;
  const RacePlan h = heuristic_plan(p);
  EXPECT_DOUBLE_EQ(h.laps[3].battery_delta_j, -1e6);
  EXPECT_DOUBLE_EQ(h.laps[4].fuel_j, 70e6);
  EXPECT_DOUBLE_EQ(h.laps[0].battery_delta_j, (0.5e6 - 3e6 + 1e6) / 9);
  EXPECT_DOUBLE_EQ(h.laps[0].fuel_j, (17.0 * test::kH - 70e6) / 9);
  EXPECT_NEAR(h.fuel_left_kg, 1.0, 1e-9);
  EXPECT_NEAR(h.final_battery_j, 0.5e6, 1e-6);
}

// The 2026 form: the store to mid-window on the first lap, held, emptied on the last; the fuel
// as (69). A forced ΔE_b moves the store, and the next free lap brings it back.
TEST(Heuristic, HoldMidWindowHoldsTheStoreAndEndsAtTheRequirement) {
  auto q = std::make_shared<test::QuadraticModel>();
  RaceProblem p = test::quadratic_problem(q, 10, 18.0);
  p.initial_battery_j = 4e6;
  p.final_battery_min_j = 0.5e6;
  p.laps[3].fixed_battery_delta_j = 1e6;
  const RacePlan h = heuristic_plan(p, HeuristicRule::kHoldMidWindow);
  ASSERT_EQ(h.laps.size(), 10u);
  EXPECT_DOUBLE_EQ(h.laps[0].battery_delta_j, -2e6);  // 4 MJ -> the middle of the 4 MJ window
  EXPECT_DOUBLE_EQ(h.laps[1].battery_delta_j, 0.0);
  EXPECT_DOUBLE_EQ(h.laps[3].battery_delta_j, 1e6);   // forced: 2 -> 3 MJ
  EXPECT_DOUBLE_EQ(h.laps[4].battery_delta_j, -1e6);  // back to 2 MJ
  EXPECT_DOUBLE_EQ(h.laps[4].battery_j, 3e6);
  for (int i = 5; i < 9; ++i) EXPECT_DOUBLE_EQ(h.laps[i].battery_j, 2e6) << i;
  EXPECT_DOUBLE_EQ(h.laps[9].battery_delta_j, 0.5e6 - 2e6);
  EXPECT_NEAR(h.final_battery_j, 0.5e6, 1e-6);
  for (const PlanLap& l : h.laps) EXPECT_DOUBLE_EQ(l.fuel_j, 18.0 * test::kH / 10);  // (69)
  EXPECT_TRUE(h.warnings.empty()) << h.warnings.front();
  EXPECT_STREQ(heuristic_rule_name(HeuristicRule::kHoldMidWindow), "hold-mid-window");
  EXPECT_STREQ(heuristic_rule_name(HeuristicRule::kEqualSplit), "equal-split");
}

TEST(Heuristic, OptimalPlanIsNotSlowerAndComparisonAddsUp) {
  auto q = std::make_shared<test::QuadraticModel>();
  q->lower_correction = true;
  const RaceProblem p = test::quadratic_problem(q);
  const RaceSolution opt = solve_race(p);
  ASSERT_TRUE(opt.ok());
  const RacePlan h = heuristic_plan(p);
  const PlanComparison c = compare_plans(opt.plan, h);  // Δ := heuristic - optimal
  ASSERT_EQ(c.race_time_diff_s.size(), 58u);
  EXPECT_DOUBLE_EQ(c.race_time_diff_s.front(), 0.0);  // (68): the sum runs to lap i - 1
  double sum = 0.0;
  for (int i = 0; i < 57; ++i) {
    EXPECT_DOUBLE_EQ(c.mass_diff_kg[i], h.laps[i].mass_kg - opt.plan.laps[i].mass_kg);  // (66)
    EXPECT_DOUBLE_EQ(c.lap_time_diff_s[i], h.laps[i].lap_time_s - opt.plan.laps[i].lap_time_s);
    EXPECT_NEAR(c.race_time_diff_s[i], sum, 1e-9);
    sum += c.lap_time_diff_s[i];
  }
  EXPECT_NEAR(c.total_s, h.race_time_s - opt.plan.race_time_s, 1e-9);
  EXPECT_GT(c.total_s, 0.01);  // the heuristic sits on the battery correction late in the race
  // Same energy used in total: the difference is only in its allocation.
  EXPECT_NEAR(h.final_fuel_used_j, opt.plan.final_fuel_used_j, 1.0);
  EXPECT_GT(c.mass_diff_kg[30], 0.0);  // the optimum burns fuel earlier: a lighter car mid-race
  EXPECT_THROW(compare_plans(opt.plan, heuristic_plan(test::quadratic_problem(q, 10))), InputError);
}

TEST(EvaluatePlan, ListsBrokenConstraints) {
  auto q = std::make_shared<test::QuadraticModel>();
  const RaceProblem p = test::quadratic_problem(q, 3, 5.0);
  std::vector<Allocation> a(3, {80e6, -2e6});
  const RacePlan plan = evaluate_plan(p, a);
  bool fuel = false, battery = false;
  for (const auto& w : plan.warnings) {
    fuel = fuel || w.rfind("(6)", 0) == 0;
    battery = battery || w.rfind("(10)-(11)", 0) == 0;
  }
  EXPECT_TRUE(fuel);
  EXPECT_TRUE(battery);
  EXPECT_THROW(evaluate_plan(p, std::vector<Allocation>(2)), InputError);
}

}  // namespace
}  // namespace pitwall::engine
