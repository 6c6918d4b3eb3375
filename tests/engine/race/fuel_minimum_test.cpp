// The least fuel load that finishes the race (finishing_fuel_load_range) on analytic maps whose
// feasibility limit is known in closed form: exact also when the map's lowest mass is above the
// car's dry mass (the car must carry fuel to every lap's start), checked against Problem 1
// itself at ±0.1 kg and against a bisection over Problem 1's feasibility.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "engine/model/error.hpp"
#include "engine/race/fuel_sweep.hpp"
#include "engine/race/race_bounds.hpp"
#include "engine/race/race_events.hpp"
#include "engine/race/race_feasibility.hpp"
#include "engine/race/race_solver.hpp"
#include "race_fixtures.hpp"
#include "tests/support/input_error.hpp"

namespace pitwall::engine {
namespace {

using test::kH;
using test::kNominalFuel;
using test::QuadraticModel;

constexpr double kCar = 752.0;
constexpr int kLaps = 57;
// The model's least fuel per lap: 0.5 x 77 MJ at 44 MJ/kg = 0.875 kg; most 1.3 x = 2.275 kg.
constexpr double kLeastPerLapKg = 0.5 * kNominalFuel / kH;
constexpr double kMostPerLapKg = 1.3 * kNominalFuel / kH;

// A map whose lowest mass is 20 kg above the car's dry mass: the car must still carry 20 kg at
// the start of lap 57 after at least 56 x 0.875 kg, so m_f >= 20 + 49 = 69 kg, although the
// smallest allocations alone need only 57 x 0.875 = 49.875 kg (the old lower bound).
std::shared_ptr<QuadraticModel> heavy_floor_map() {
  auto q = std::make_shared<QuadraticModel>();
  q->r.mass_kg = {kCar + 20.0, kCar + 200.0};
  return q;
}
constexpr double kHeavyFloorMinimumKg = 20.0 + (kLaps - 1) * kLeastPerLapKg;  // 69 kg

using testing::field_of;

TEST(MinimumFuelLoad, ExactWhenTheMapsLowestMassIsAboveTheCarsDryMass) {
  ASSERT_NEAR(kHeavyFloorMinimumKg, 69.0, 1e-12);
  const auto q = heavy_floor_map();
  const FuelLoadRange r = finishing_fuel_load_range(test::quadratic_problem(q, kLaps, 100.0));
  EXPECT_NEAR(r.min_kg, kHeavyFloorMinimumKg, 1e-9);
  EXPECT_EQ(r.min_lap, kLaps);  // set by lap 57's mass range, not by the budget (6)
  EXPECT_NEAR(r.max_kg, 200.0, 1e-9);
  EXPECT_EQ(r.max_lap, 1);
  EXPECT_GT(r.min_kg, kLaps * kLeastPerLapKg + 19.0);  // far above the smallest allocations

  // Problem 1 is feasible 0.1 kg above the minimum: the car reaches lap 57 inside the map.
  const RaceSolution above = solve_race(test::quadratic_problem(q, kLaps, r.min_kg + 0.1));
  ASSERT_TRUE(above.ok()) << above.reason;
  EXPECT_GE(above.plan.laps.back().mass_kg, kCar + 20.0 - 1e-9);
  EXPECT_LE(above.plan.laps.back().mass_kg, kCar + 20.0 + 0.1 + 1e-6);
  for (const PlanLap& l : above.plan.laps) EXPECT_TRUE(l.in_range) << l.lap;

  // And infeasible 0.1 kg below, naming fuel_load_kg, the binding constraint and the minimum.
  const RaceSolution below = solve_race(test::quadratic_problem(q, kLaps, r.min_kg - 0.1));
  EXPECT_EQ(below.status, RaceStatus::kInfeasible);
  EXPECT_EQ(below.binding_constraint, "map range: mass at lap 57");
  EXPECT_EQ(below.binding_lap, kLaps);
  EXPECT_NEAR(below.minimum_fuel_load_kg, kHeavyFloorMinimumKg, 1e-9);
  EXPECT_NE(below.reason.find("fuel_load_kg"), std::string::npos) << below.reason;
  EXPECT_NE(below.reason.find("too small to finish"), std::string::npos) << below.reason;
  EXPECT_NE(below.reason.find("the least fuel load that finishes is 69 kg"), std::string::npos)
      << below.reason;
  EXPECT_TRUE(below.plan.laps.empty());
}

TEST(MinimumFuelLoad, AgreesWithABisectionOverProblem1sFeasibility) {
  const auto q = heavy_floor_map();
  auto finishes = [&](double kg) {
    return solve_race(test::quadratic_problem(q, kLaps, kg)).status != RaceStatus::kInfeasible;
  };
  double lo = 30.0, hi = 120.0;  // both inside the first lap's mass range [20, 200] kg of fuel
  ASSERT_FALSE(finishes(lo));
  ASSERT_TRUE(finishes(hi));
  while (hi - lo > 0.01) {
    const double mid = 0.5 * (lo + hi);
    (finishes(mid) ? hi : lo) = mid;
  }
  const FuelLoadRange r = finishing_fuel_load_range(test::quadratic_problem(q, kLaps, 100.0));
  EXPECT_NEAR(r.min_kg, 0.5 * (lo + hi), 0.01);
}

TEST(MinimumFuelLoad, BelowTheFirstLapsMassRangeTheInputErrorNamesTheMinimum) {
  const auto q = heavy_floor_map();
  std::string limit, message;
  // 10 kg: 762 kg, below the map's 772 kg. The limit is the least fuel load that finishes
  // (69 kg), not the first map's 20 kg.
  EXPECT_EQ(
      field_of([&] { solve_race(test::quadratic_problem(q, kLaps, 10.0)); }, &limit, &message),
      "fuel_load_kg");
  EXPECT_EQ(limit, ">= 69 kg");
  EXPECT_NE(message.find("too small to finish"), std::string::npos) << message;
  EXPECT_NE(message.find("lap 57"), std::string::npos) << message;
  // Above the first lap's range: the most that finishes.
  EXPECT_EQ(field_of([&] { solve_race(test::quadratic_problem(q, kLaps, 210.0)); }, &limit),
            "fuel_load_kg");
  EXPECT_EQ(limit, "<= 200 kg");
}

TEST(MinimumFuelLoad, AnInLapMassFloorAndTheReserveAndAMidRaceCeiling) {
  // Laps 1-29 and 31-57 on the base map (mass 700-900 kg), lap 30 on one whose lowest mass is
  // 800 kg: the car must carry 48 kg to lap 30 after >= 29 x 0.875 kg, m_f >= 73.375 kg; the
  // budget with a 2 kg reserve needs only 51.875 kg.
  auto base = std::make_shared<QuadraticModel>();
  auto floor30 = std::make_shared<QuadraticModel>();
  floor30->r.mass_kg = {800.0, 900.0};
  // Lap 10's map ends at 850 kg: at most 98 kg of fuel there, after at most 9 x 2.275 kg.
  auto ceiling10 = std::make_shared<QuadraticModel>();
  ceiling10->r.mass_kg = {700.0, 850.0};
  RaceProblem p = test::quadratic_problem(base, kLaps, 100.0);
  p.laps[29].model = floor30;
  p.laps[9].model = ceiling10;
  p.final_fuel_min_kg = 2.0;
  const FuelLoadRange r = finishing_fuel_load_range(p);
  const double expected_min = (800.0 - kCar) + 29 * kLeastPerLapKg;
  const double expected_max = (850.0 - kCar) + 9 * kMostPerLapKg;
  EXPECT_NEAR(r.min_kg, expected_min, 1e-9);
  EXPECT_EQ(r.min_lap, 30);
  EXPECT_NEAR(r.max_kg, expected_max, 1e-9);
  EXPECT_EQ(r.max_lap, 10);

  for (const double kg : {expected_min + 0.1, expected_max - 0.1}) {
    p.fuel_load_kg = kg;
    const RaceSolution s = solve_race(p);
    ASSERT_TRUE(s.ok()) << kg << ": " << s.reason;
    EXPECT_GE(s.plan.laps[29].mass_kg, 800.0 - 1e-9);
    EXPECT_LE(s.plan.laps[9].mass_kg, 850.0 + 1e-9);
    EXPECT_GE(s.plan.fuel_left_kg, 2.0 - 1e-9);
  }
  p.fuel_load_kg = expected_min - 0.1;
  RaceSolution s = solve_race(p);
  EXPECT_EQ(s.status, RaceStatus::kInfeasible);
  EXPECT_EQ(s.binding_constraint, "map range: mass at lap 30");
  EXPECT_NE(s.reason.find("fuel_load_kg"), std::string::npos) << s.reason;
  p.fuel_load_kg = expected_max + 0.1;
  s = solve_race(p);
  EXPECT_EQ(s.status, RaceStatus::kInfeasible);
  EXPECT_EQ(s.binding_constraint, "map range: mass at lap 10");
  EXPECT_NE(s.reason.find("too large"), std::string::npos) << s.reason;
  EXPECT_NEAR(s.minimum_fuel_load_kg, expected_min, 1e-9);

  // Without the floor the budget (6) binds: the smallest allocations plus the reserve.
  p.laps[29].model = base;
  const FuelLoadRange budget = finishing_fuel_load_range(p);
  EXPECT_NEAR(budget.min_kg, kLaps * kLeastPerLapKg + 2.0, 1e-9);
  EXPECT_EQ(budget.min_lap, 0);
}

TEST(MinimumFuelLoad, AMinimumAboveTheTankSaysSo) {
  RaceProblem p = test::quadratic_problem(heavy_floor_map(), kLaps, 60.0);
  p.fuel_load_max_kg = 65.0;
  const RaceSolution s = solve_race(p);
  EXPECT_EQ(s.status, RaceStatus::kInfeasible);
  EXPECT_NE(s.reason.find("tank capacity / fuel allowance of 65 kg"), std::string::npos)
      << s.reason;
}

TEST(MinimumFuelLoad, MapsThatCannotBeChainedFinishWithNoFuelLoad) {
  // Lap 2's map starts above lap 1's top: the car can never be heavier on lap 2.
  auto first = std::make_shared<QuadraticModel>();
  first->r.mass_kg = {760.0, 800.0};
  auto second = std::make_shared<QuadraticModel>();
  second->r.mass_kg = {850.0, 900.0};
  RaceProblem p = test::quadratic_problem(first, 2, 20.0);
  p.laps[1].model = second;
  EXPECT_TRUE(finishing_fuel_load_range(p).empty());
  const RaceSolution s = solve_race(p);
  EXPECT_EQ(s.status, RaceStatus::kInfeasible);
  EXPECT_EQ(s.binding_constraint, "map range: mass at lap 1");
  EXPECT_NE(s.reason.find("no fuel load finishes"), std::string::npos) << s.reason;
  EXPECT_TRUE(std::isnan(s.minimum_fuel_load_kg));
}

TEST(MinimumFuelLoad, TheSweepReportsItAsTheCurvesLowerEnd) {
  const auto q = heavy_floor_map();
  const RaceProblem base = test::quadratic_problem(q, kLaps, 100.0);
  // From 10 kg, below even the first lap's map (20 kg): points, not an error.
  const FuelSweepResult r = sweep_fuel_load(base, {10.0, 90.0, 9, true, 0.1});
  EXPECT_NEAR(r.minimum_fuel_load_kg, kHeavyFloorMinimumKg, 0.1);
  EXPECT_NEAR(r.maximum_fuel_load_kg, 200.0, 1e-9);
  ASSERT_EQ(r.points.size(), 9u);  // 10, 20, ..., 90
  for (const FuelSweepPoint& p : r.points) {
    if (p.fuel_load_kg < r.minimum_fuel_load_kg) {
      EXPECT_EQ(p.status, RaceStatus::kInfeasible) << p.fuel_load_kg;
      EXPECT_TRUE(std::isnan(p.race_time_s));
    } else {
      EXPECT_TRUE(p.status == RaceStatus::kOptimal || p.status == RaceStatus::kAcceptable)
          << p.fuel_load_kg;
    }
  }
  EXPECT_EQ(r.points[5].status, RaceStatus::kInfeasible);  // 60 kg does not finish
  EXPECT_TRUE(std::isfinite(r.points[6].race_time_s));     // 70 kg does
  for (const FuelSweepPoint& p : r.refinement) EXPECT_GE(p.fuel_load_kg, r.minimum_fuel_load_kg);
  EXPECT_TRUE(r.optimum.ok());
  EXPECT_GE(r.optimal_fuel_load_kg, r.minimum_fuel_load_kg);

  // A range wholly below the minimum: every point infeasible, the minimum reported.
  const FuelSweepResult none = sweep_fuel_load(base, {5.0, 15.0, 3, true, 0.1});
  for (const FuelSweepPoint& p : none.points) EXPECT_EQ(p.status, RaceStatus::kInfeasible);
  EXPECT_NEAR(none.minimum_fuel_load_kg, kHeavyFloorMinimumKg, 1e-9);
  EXPECT_TRUE(std::isnan(none.optimal_fuel_load_kg));
  ASSERT_FALSE(none.warnings.empty());
  EXPECT_NE(none.warnings.front().find("69"), std::string::npos) << none.warnings.front();
}

TEST(MinimumFuelLoad, MpcMeasurementsOutsideTheMassRangeNameTheExactFuelUse) {
  RaceSetup s;
  s.laps = kLaps;
  s.maps.normal = heavy_floor_map();
  s.fuel_load_kg = 100.0;
  s.car_mass_kg = kCar;
  s.h_lhv_j_per_kg = kH;
  // At lap 30 with 85 kg used: 15 kg left, below the map's 20 kg. Laps 30..57 need at least
  // 20 + 27 x 0.875 = 43.625 kg in the tank at lap 30, so at most 56.375 kg may have been used.
  std::string limit;
  EXPECT_EQ(field_of(
                [&] {
                  mpc_problem(s, {}, {30, 85.0 * kH, 2e6});
                },
                &limit),
            "measured.fuel_used_j");
  const double max_used_mj = (100.0 - (20.0 + 27 * kLeastPerLapKg)) * kH * 1e-6;
  EXPECT_NE(limit.find(race::fmt_mj(max_used_mj * 1e6)), std::string::npos) << limit;
}

}  // namespace
}  // namespace pitwall::engine
