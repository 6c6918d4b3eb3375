// The race analyses of §VI: the car mass by eq. (12), Fig. 13's cost of a fuel load off the
// optimum, and Fig. 14's overtake scenario scaled to a race's laps, on analytic maps.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "engine/race/fuel_sweep.hpp"
#include "engine/race/overtake_scenario.hpp"
#include "engine/race/race_plan.hpp"
#include "race_fixtures.hpp"

namespace pitwall::engine {
namespace {

using test::kH;
using test::kNominalFuel;
using test::QuadraticModel;

TEST(CarMass, BurningFuelLightensTheCarByItsMass) {
  // 44 MJ at 44 MJ/kg is one kilogram (12).
  EXPECT_DOUBLE_EQ(mass_after_fuel_kg(800.0, 44e6, 44e6), 799.0);
  EXPECT_DOUBLE_EQ(mass_after_fuel_kg(800.0, 0.0, 44e6), 800.0);
}

TEST(CarMass, EveryPlannedLapStartsLighterByTheFuelOfTheLapBefore) {
  const auto model = std::make_shared<QuadraticModel>();
  RaceProblem p = test::quadratic_problem(model, 10, 40.0);
  p.initial_fuel_used_j = 8.8e6;  // 0.2 kg already burnt: m[1] from (12)-(13)
  EXPECT_DOUBLE_EQ(p.initial_mass_kg(), 752.0 + 40.0 - 0.2);
  const std::vector<Allocation> alloc(10, Allocation{kNominalFuel * 0.4, 0.0});
  const RacePlan plan = evaluate_plan(p, alloc);
  for (std::size_t i = 1; i < plan.laps.size(); ++i) {
    EXPECT_NEAR(plan.laps[i - 1].mass_kg - plan.laps[i].mass_kg, alloc[i - 1].fuel_j / kH, 1e-9);
  }
  EXPECT_NEAR(plan.final_mass_kg, p.initial_mass_kg() - 10 * alloc[0].fuel_j / kH, 1e-9);
}

FuelSweepResult v_shaped_sweep() {
  // Race time 1000 s at 100 kg, rising 2 s per kg below and 1 s per kg above, on a 10 kg grid.
  FuelSweepResult r;
  for (int kg = 80; kg <= 120; kg += 10) {
    FuelSweepPoint p;
    p.fuel_load_kg = kg;
    p.race_time_s = 1000.0 + (kg < 100 ? 2.0 * (100 - kg) : 1.0 * (kg - 100));
    r.points.push_back(p);
  }
  r.optimal_fuel_load_kg = 100.0;
  r.optimal_race_time_s = 1000.0;
  return r;
}

TEST(FuelLoadSensitivity, FivePercentOffTheOptimumCostsAlongTheCurve) {
  const auto s = fuel_load_sensitivity(v_shaped_sweep());
  ASSERT_TRUE(s.has_value());
  EXPECT_DOUBLE_EQ(s->minus_5pct_fuel_kg, 95.0);
  EXPECT_DOUBLE_EQ(s->plus_5pct_fuel_kg, 105.0);
  EXPECT_NEAR(s->minus_5pct_cost_s, 10.0, 1e-9);  // 5 kg x 2 s/kg
  EXPECT_NEAR(s->plus_5pct_cost_s, 5.0, 1e-9);    // 5 kg x 1 s/kg
  EXPECT_NEAR(s->minus_5pct_cost_pct, 1.0, 1e-9);
  EXPECT_NEAR(s->plus_5pct_cost_pct, 0.5, 1e-9);
}

TEST(FuelLoadSensitivity, OutsideTheGridIsUnknownAndNoOptimumNoReading) {
  FuelSweepResult r = v_shaped_sweep();
  r.points.pop_back();
  r.points.pop_back();  // the grid now ends at 100 kg
  const auto s = fuel_load_sensitivity(r);
  ASSERT_TRUE(s.has_value());
  EXPECT_TRUE(std::isnan(s->plus_5pct_cost_s));
  EXPECT_NEAR(s->minus_5pct_cost_s, 10.0, 1e-9);
  EXPECT_TRUE(std::isnan(sweep_race_time_at_s(r, 79.0)));
  r.optimal_race_time_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(fuel_load_sensitivity(r).has_value());
}

TEST(OvertakeScenario, LapsScaleFromThePapers57) {
  EXPECT_EQ(scaled_lap(10, 57), 10);
  EXPECT_EQ(scaled_lap(45, 57), 45);
  EXPECT_EQ(scaled_lap(10, 44), 8);   // 7.7 rounds to 8
  EXPECT_EQ(scaled_lap(35, 44), 27);  // 27.0
  EXPECT_EQ(scaled_lap(1, 8), 1);     // never before the first lap
  const auto stops = overtake_scenario_pit_stops(57);
  ASSERT_EQ(stops.size(), 2u);
  EXPECT_EQ(stops[0].in_lap, 10);
  EXPECT_EQ(stops[1].in_lap, 35);
}

TEST(OvertakeScenario, TheOvertakeBurnsMoreThanTheEvenShareAndDrawsTheBattery) {
  RaceSetup s;
  s.laps = 57;
  s.maps.normal = std::make_shared<QuadraticModel>();
  s.maps.in_lap = std::make_shared<QuadraticModel>();
  s.maps.out_lap = std::make_shared<QuadraticModel>();
  s.fuel_load_kg = 100.0;
  s.car_mass_kg = 752.0;
  s.h_lhv_j_per_kg = kH;
  s.battery_window_j = 4e6;
  const SimulationScenario sc = overtake_scenario(s);
  ASSERT_EQ(sc.overrides.size(), 2u);
  EXPECT_EQ(sc.overrides[0].lap, 45);
  EXPECT_EQ(sc.overrides[1].lap, 46);
  const double even_j = s.fuel_load_kg * kH / s.laps;
  for (const auto& o : sc.overrides) {
    ASSERT_TRUE(o.fuel_j && o.battery_delta_j);
    EXPECT_NEAR(*o.fuel_j, 1.05 * even_j, 1e-6);
    EXPECT_LT(*o.battery_delta_j, 0.0);     // drawn from the battery
    EXPECT_GE(*o.battery_delta_j, -1.0e6);  // at most 1 MJ per lap
  }
}

}  // namespace
}  // namespace pitwall::engine
