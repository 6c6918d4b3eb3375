// The regulation loader: both shipped sets load with their documented values, bad input is
// named with its limit, and a car is checked against a regulation set.
#include <cmath>

#include <gtest/gtest.h>

#include "api/car_io.hpp"
#include "loader_test_util.hpp"

namespace pitwall {
namespace {

using nlohmann::json;
using test::problem_for;
using test::problems_of;

std::vector<engine::FieldProblem> rules_problems(const json& doc) {
  return problems_of([&] { api::regulations_from_json(doc, "rules.json"); });
}

TEST(RegulationsLoader, HybridEraSet) {
  const auto r = api::resolve_regulations("f1-2014-2021", "--regulations");
  EXPECT_EQ(r.name, "f1-2014-2021");
  EXPECT_DOUBLE_EQ(r.fuel_mass_flow_max_kg_per_s, 100.0 / 3600.0);
  EXPECT_TRUE(std::isinf(r.fuel_energy_flow_max_w));
  EXPECT_DOUBLE_EQ(r.mgu_k_power_max_w, 120e3);
  EXPECT_EQ(r.mgu_k_limit_point, engine::PowerMeasurePoint::kMechanical);
  EXPECT_TRUE(r.mgu_k_deploy_taper.empty());
  EXPECT_TRUE(r.mgu_h_allowed);
  EXPECT_DOUBLE_EQ(r.battery_window_j, 4e6);
  EXPECT_DOUBLE_EQ(r.es_to_k_max_per_lap_j, 4e6);
  EXPECT_DOUBLE_EQ(r.k_to_es_max_per_lap_j, 2e6);
  EXPECT_DOUBLE_EQ(r.race_fuel_max_kg, 110.0);
  EXPECT_DOUBLE_EQ(r.minimum_mass_kg, 752.0);
  EXPECT_NEAR(r.pit_lane_speed_limit_mps, 22.2222, 1e-4);
  // P_f,max = 100 kg/h x 43.44 MJ/kg.
  EXPECT_NEAR(engine::fuel_power_max_w(r, 43.44e6), 1.206667e6, 1.0);
}

TEST(RegulationsLoader, Set2026) {
  const auto r = api::resolve_regulations("f1-2026", "--regulations");
  EXPECT_TRUE(std::isinf(r.fuel_mass_flow_max_kg_per_s));
  EXPECT_NEAR(r.fuel_energy_flow_max_w, 3000e6 / 3600.0, 1e-6);
  EXPECT_FALSE(r.mgu_h_allowed);
  EXPECT_DOUBLE_EQ(r.mgu_k_power_max_w, 350e3);
  EXPECT_EQ(r.mgu_k_limit_point, engine::PowerMeasurePoint::kDc);
  ASSERT_EQ(r.mgu_k_deploy_taper.size(), 3u);
  EXPECT_NEAR(r.mgu_k_deploy_taper[1].v_mps * 3.6, 340.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.mgu_k_deploy_taper[1].p_max_w, 100e3);
  EXPECT_TRUE(std::isinf(r.es_to_k_max_per_lap_j));
  EXPECT_DOUBLE_EQ(r.k_to_es_max_per_lap_j, 8.5e6);
  EXPECT_TRUE(std::isinf(r.race_fuel_max_kg));
  EXPECT_DOUBLE_EQ(r.minimum_mass_kg, 768.0);
  // C5.12.4 (before the Miami package), C5.2.8(ii), C5.2.10, B7.1.
  EXPECT_DOUBLE_EQ(r.mgu_k_full_throttle_harvest_max_w, 250e3);
  ASSERT_EQ(r.mgu_k_overtake_taper.size(), 2u);
  EXPECT_NEAR(r.mgu_k_overtake_taper[0].v_mps * 3.6, 337.5, 1e-9);
  EXPECT_NEAR(r.mgu_k_overtake_taper[1].v_mps * 3.6, 355.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.mgu_k_overtake_taper[1].p_max_w, 0.0);
  EXPECT_DOUBLE_EQ(r.overtake_recharge_bonus_j, 0.5e6);
  EXPECT_TRUE(r.active_aero);
  // The energy-flow limit binds whatever the fuel's heating value.
  EXPECT_NEAR(engine::fuel_power_max_w(r, 43.44e6), 833333.333, 1e-3);
}

TEST(RegulationsLoader, RoundTrip) {
  for (const char* name : {"f1-2014-2021", "f1-2026"}) {
    const auto r = api::resolve_regulations(name, "--regulations");
    const json doc = api::to_json(r);
    const json again = api::to_json(api::regulations_from_json(doc, "round trip"));
    ASSERT_EQ(doc.dump(), again.dump()) << name;
  }
}

TEST(RegulationsLoader, MissingUnknownAndWrongType) {
  json doc = test::shipped("regulations/f1-2014-2021.json");
  doc.erase("minimum_mass_kg");
  doc.erase("k_to_es_max_per_lap_j");
  doc["drs_allowed"] = true;
  doc["mgu_h_allowed"] = "yes";
  doc["mgu_k"]["power_max_w"] = "120 kW";
  doc["mgu_k"]["deploy_taper"] = 5;
  const auto problems = rules_problems(doc);
  EXPECT_EQ(problem_for(problems, "rules.json: minimum_mass_kg").message, "is missing");
  EXPECT_EQ(problem_for(problems, "rules.json: k_to_es_max_per_lap_j").message,
            "is missing (null means unlimited)");
  EXPECT_EQ(problem_for(problems, "rules.json: drs_allowed").message, "is not a known field");
  EXPECT_EQ(problem_for(problems, "rules.json: mgu_h_allowed").message,
            "must be true or false, not string");
  EXPECT_EQ(problem_for(problems, "rules.json: mgu_k/power_max_w").message,
            "must be a number, not string");
  EXPECT_EQ(problem_for(problems, "rules.json: mgu_k/deploy_taper").message,
            "must be a non-empty array or null");
  EXPECT_EQ(problems.size(), 6u);
}

struct RulesRangeCase {
  std::string pointer;
  json value;
  std::string field;
  std::string limit;
};

class RegulationsRangeTest : public ::testing::TestWithParam<RulesRangeCase> {};

TEST_P(RegulationsRangeTest, OutOfRangeValueIsNamedWithItsLimit) {
  const auto& c = GetParam();
  json doc = test::shipped("regulations/f1-2026.json");
  doc[json::json_pointer(c.pointer)] = c.value;
  const auto problems = rules_problems(doc);
  ASSERT_EQ(problems.size(), 1u) << c.pointer;
  EXPECT_EQ(problems[0].field, "rules.json: " + c.field);
  EXPECT_EQ(problems[0].limit, c.limit);
}

INSTANTIATE_TEST_SUITE_P(
    PhysicalRanges, RegulationsRangeTest,
    ::testing::Values(
        RulesRangeCase{"/minimum_mass_kg", 0.0, "minimum_mass_kg", "0 < minimum_mass_kg <= 5000"},
        RulesRangeCase{"/pit_lane_speed_limit_kph", -80.0, "pit_lane_speed_limit_kph",
                       "0 < pit_lane_speed_limit_kph <= 400"},
        RulesRangeCase{"/battery_window_j", 0.0, "battery_window_j",
                       "0 < battery_window_j <= 1e+08"},
        RulesRangeCase{"/k_to_es_max_per_lap_j", -1.0, "k_to_es_max_per_lap_j",
                       "0 <= k_to_es_max_per_lap_j <= 1e+08"},
        RulesRangeCase{"/fuel_energy_flow_max_mj_per_h", 0.0, "fuel_energy_flow_max_mj_per_h",
                       "0 < fuel_energy_flow_max_mj_per_h <= 100000"},
        // No fuel limit at all: engine power would be unbounded.
        RulesRangeCase{"/fuel_energy_flow_max_mj_per_h", nullptr, "fuel_mass_flow_max_kg_per_h",
                       "at least one fuel-flow limit"},
        RulesRangeCase{"/mgu_k/limit_measured_at", "wheel", "mgu_k/limit_measured_at",
                       "\"mechanical\" or \"dc\""},
        RulesRangeCase{"/mgu_k/deploy_taper/2/v_kph", 300.0, "mgu_k/deploy_taper/2/v_kph",
                       "increasing v_kph"},
        RulesRangeCase{"/mgu_k/deploy_taper/0/p_max_w", -1.0, "mgu_k/deploy_taper/0/p_max_w",
                       "0 <= p_max_w <= 2e+06"},
        RulesRangeCase{"/mgu_k/overtake_taper/1/v_kph", 330.0, "mgu_k/overtake_taper/1/v_kph",
                       "increasing v_kph"},
        RulesRangeCase{"/mgu_k/overtake_taper/0/p_max_w", 3e6, "mgu_k/overtake_taper/0/p_max_w",
                       "0 <= p_max_w <= 2e+06"},
        RulesRangeCase{"/mgu_k/full_throttle_harvest_max_w", -250e3,
                       "mgu_k/full_throttle_harvest_max_w",
                       "0 <= full_throttle_harvest_max_w <= 2e+06"},
        RulesRangeCase{"/overtake_recharge_bonus_j", -0.5e6, "overtake_recharge_bonus_j",
                       "0 <= overtake_recharge_bonus_j <= 1e+08"},
        RulesRangeCase{"/active_aero", "yes", "active_aero", "true or false"}));

TEST(RegulationsLoader, The2026AdditionsAreOptional) {
  // A 2014-21 document has none of them: no superclip, no Overtake, no active aero.
  const auto r = api::resolve_regulations("f1-2014-2021", "--regulations");
  EXPECT_TRUE(std::isinf(r.mgu_k_full_throttle_harvest_max_w));
  EXPECT_TRUE(r.mgu_k_overtake_taper.empty());
  EXPECT_EQ(r.overtake_recharge_bonus_j, 0.0);
  EXPECT_FALSE(r.active_aero);
  const json doc = api::to_json(r);
  EXPECT_FALSE(doc.contains("active_aero"));
  EXPECT_FALSE(doc.at("mgu_k").contains("full_throttle_harvest_max_w"));
}

TEST(RegulationsLoader, CarBelowMinimumMassNamesBoth) {
  const auto car = api::resolve_car("f1-2021-public", "--car");
  const auto rules = api::resolve_regulations("f1-2026", "--regulations");
  const auto problems = problems_of([&] {
    api::check_car_against_regulations(car, "cars/f1-2021-public.json", rules,
                                       "regulations/f1-2026.json");
  });
  // Mass, MGU-H and Straight Mode: the three 2026 rules the 2021 car breaks.
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_EQ(problems[0].field, "cars/f1-2021-public.json: mass_car_kg");
  EXPECT_NE(problems[0].message.find("regulations/f1-2026.json: minimum_mass_kg = 768 kg"),
            std::string::npos)
      << problems[0].message;
  EXPECT_EQ(problems[0].limit, ">= 768 kg");
  // The same car is legal under the rules it was built for.
  EXPECT_TRUE(problems_of([&] {
                api::check_car_against_regulations(
                    car, "car", api::resolve_regulations("f1-2014-2021", "--regulations"), "rules");
              }).empty());
}

TEST(RegulationsLoader, A2021CarUnder2026RulesIsToldWhichRulesItBreaks) {
  auto car = api::resolve_car("f1-2021-public", "--car");
  car.mass_car_kg = 800.0;
  const auto rules = api::resolve_regulations("f1-2026", "x");
  auto problems = problems_of(
      [&] { api::check_car_against_regulations(car, "car.json", rules, "rules.json"); });
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0].field, "car.json: mgu_h");
  EXPECT_NE(problems[0].message.find("rules.json: mgu_h_allowed = false"), std::string::npos)
      << problems[0].message;
  EXPECT_EQ(problems[1].field, "car.json: straight_mode");
  EXPECT_NE(problems[1].message.find("B7.1"), std::string::npos) << problems[1].message;
  // With the 2026 fields the car is legal.
  car.has_mgu_h = false;
  car.has_straight_mode = true;
  car.straight_mode = {0.6, 0.8};
  EXPECT_TRUE(problems_of([&] {
                api::check_car_against_regulations(car, "car.json", rules, "rules.json");
              }).empty());
}

TEST(CarLoader, StraightModeIsOptionalAndRangeChecked) {
  json doc = test::shipped("cars/f1-2021-public.json");
  const auto plain = api::car_from_json(doc, "car.json");
  EXPECT_FALSE(plain.has_straight_mode);
  EXPECT_FALSE(api::to_json(plain).contains("straight_mode"));
  doc["straight_mode"] = {{"drag_factor", 0.6}, {"downforce_factor", 0.75}};
  const auto car = api::car_from_json(doc, "car.json");
  EXPECT_TRUE(car.has_straight_mode);
  EXPECT_DOUBLE_EQ(car.straight_mode.drag_factor, 0.6);
  EXPECT_DOUBLE_EQ(car.straight_mode.downforce_factor, 0.75);
  EXPECT_EQ(api::to_json(car).at("straight_mode"), doc.at("straight_mode"));
  doc["straight_mode"]["drag_factor"] = 1.5;
  const auto problems = problems_of([&] { api::car_from_json(doc, "car.json"); });
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].field, "car.json: straight_mode/drag_factor");
}

TEST(RegulationsLoader, EngineWithoutPowerAtTheFuelLimitIsRejected) {
  auto car = api::resolve_car("f1-2021-public", "--car");
  car.mass_car_kg = 800.0;
  car.p_e0_w = 500e3;  // more than eta_e x 833 kW
  const auto problems = problems_of([&] {
    api::check_car_against_regulations(car, "car", api::resolve_regulations("f1-2026", "x"),
                                       "rules");
  });
  // With the MGU-H and Straight-Mode problems of the 2021 car.
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_EQ(problems[2].field, "car: engine/p_e0_w");
}

}  // namespace
}  // namespace pitwall
