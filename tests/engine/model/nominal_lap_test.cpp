// The nominal lap of §V (engine/model/nominal_lap.hpp): the race fuel spread evenly over the
// race, half of it on board.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/model/nominal_lap.hpp"

namespace pitwall::engine {
namespace {

Car car() {
  Car c;
  c.mass_car_kg = 752.0;
  c.fuel_tank_capacity_kg = 120.0;
  c.h_lhv_j_per_kg = 43.44e6;
  return c;
}

TEST(NominalLap, TheAllowanceSpreadEvenlyOverTheRace) {
  Regulations rules;
  rules.race_fuel_max_kg = 110.0;
  const NominalLap nom = nominal_lap(car(), rules, 57);
  EXPECT_EQ(nom.race_laps, 57);
  EXPECT_DOUBLE_EQ(nom.race_fuel_kg, 110.0);
  EXPECT_EQ(nom.race_fuel_source, RaceFuelSource::kAllowance);
  EXPECT_NEAR(nom.fuel_j, 110.0 * 43.44e6 / 57.0, 1e-6);  // 83.83 MJ at Bahrain
  EXPECT_DOUBLE_EQ(nom.battery_delta_j, 0.0);
  EXPECT_DOUBLE_EQ(nom.mass_kg, 752.0 + 55.0);
  EXPECT_DOUBLE_EQ(nom.battery_init_j, 2e6);
  // Fewer laps, more fuel per lap; the mass does not depend on the laps.
  const NominalLap spa = nominal_lap(car(), rules, 44);
  EXPECT_GT(spa.fuel_j, nom.fuel_j);
  EXPECT_DOUBLE_EQ(spa.mass_kg, nom.mass_kg);
}

TEST(NominalLap, TheTankWhenTheRulesAllowMoreOrSetNoLimit) {
  Regulations rules;  // no allowance
  const NominalLap nom = nominal_lap(car(), rules, 50);
  EXPECT_EQ(nom.race_fuel_source, RaceFuelSource::kTank);
  EXPECT_DOUBLE_EQ(nom.race_fuel_kg, 120.0);
  EXPECT_STREQ(race_fuel_source_name(nom.race_fuel_source), "tank capacity");
  EXPECT_STREQ(race_fuel_source_name(RaceFuelSource::kAllowance), "race fuel allowance");
}

TEST(NominalLap, UnknownRaceLapsLeaveTheFuelUnknown) {
  Regulations rules;
  rules.race_fuel_max_kg = 110.0;
  const NominalLap nom = nominal_lap(car(), rules, 0);
  EXPECT_TRUE(std::isnan(nom.fuel_j));
  EXPECT_DOUBLE_EQ(nom.mass_kg, 807.0);
}

}  // namespace
}  // namespace pitwall::engine
