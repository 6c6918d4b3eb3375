// The shipped 2026 car (data/cars/f1-2026.json, docs/model.md "The 2026 car") under the 2026
// rules: it loads and satisfies them (mass C4.1, MGU-K C5.2.7, no MGU-H C5, Straight Mode B7.1),
// cars of the other rule set are refused naming the rule, a lap on a short oval keeps the
// per-lap recharge (C5.2.10), the 4 MJ window (C5.2.9) and the deploy taper (C5.2.8(i)), and
// the request's overtake reaches the lap and raises its recharge limit by the 0.5 MJ bonus.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include <nlohmann/json.hpp>

#include "api/car_io.hpp"
#include "api/lap_request.hpp"
#include "api/lap_resolve.hpp"
#include "engine/lap/lap_solver.hpp"
#include "engine/model/error.hpp"
#include "engine/model/physics.hpp"
#include "tests/engine/lap/lap_fixtures.hpp"

namespace pitwall {
namespace {

engine::Car car_2026() {
  return api::resolve_car("f1-2026", "car");
}
engine::Regulations rules_2026() {
  return api::resolve_regulations("f1-2026", "regulations");
}

// The fields of the InputError `f` throws, joined.
template <typename F>
std::string refused_fields(F f) {
  try {
    f();
  } catch (const engine::InputError& e) {
    std::string out;
    for (const auto& p : e.problems()) out += p.field + ": " + p.message + "\n";
    return out;
  }
  return "";
}

TEST(Car2026, LoadsAndSatisfiesThe2026Rules) {
  const engine::Car car = car_2026();
  const engine::Regulations rules = rules_2026();
  EXPECT_TRUE(car.problems().empty());
  EXPECT_NO_THROW(api::check_car_against_regulations(car, "car", rules, "rules"));
  EXPECT_GE(car.mass_car_kg, rules.minimum_mass_kg);
  EXPECT_EQ(car.mass_car_kg, 768.0);
  EXPECT_FALSE(car.has_mgu_h);
  EXPECT_TRUE(car.has_straight_mode);
  // The machine reaches the rules' 350 kW DC both ways, so the rules bind, not the hardware.
  const double dc_w = rules.mgu_k_power_max_w;
  EXPECT_EQ(dc_w, 350e3);
  EXPECT_NEAR(engine::physics::mgu_k_harvest_limit_w(car, rules),
              engine::physics::shaft_power_for_dc_harvest_w(car.alpha_k_per_w, dc_w), 1e-6);
  EXPECT_NEAR(engine::physics::mgu_k_deploy_limit_w(car, rules, 50.0),
              engine::physics::shaft_power_for_dc_deploy_w(car.alpha_k_per_w, dc_w), 1e-6);
  EXPECT_LT(car.mgu_k_power_max_w, 1.1 * dc_w);
  // About 400 kW of engine power at the 3000 MJ/h energy-flow limit (C5.2.3).
  const double p_f_max = engine::fuel_power_max_w(rules, car.h_lhv_j_per_kg);
  EXPECT_NEAR(p_f_max, 3000e6 / 3600.0, 1e-6);
  const double p_e = car.eta_e_wg_open * p_f_max - car.p_e0_w;
  EXPECT_NEAR(p_e, 400e3, 5e3);
}

TEST(Car2026, CarsOfTheOtherRuleSetAreRefusedNamingTheRule) {
  const auto old_rules = api::resolve_regulations("f1-2014-2021", "regulations");
  const auto old_car = api::resolve_car("f1-2021", "car");
  const std::string a = refused_fields(
      [&] { api::check_car_against_regulations(old_car, "f1-2021", rules_2026(), "f1-2026"); });
  EXPECT_NE(a.find("f1-2021: mass_car_kg"), std::string::npos) << a;
  EXPECT_NE(a.find("f1-2021: mgu_h"), std::string::npos) << a;
  EXPECT_NE(a.find("f1-2021: straight_mode"), std::string::npos) << a;
  const std::string b = refused_fields(
      [&] { api::check_car_against_regulations(car_2026(), "f1-2026", old_rules, "2014"); });
  EXPECT_NE(b.find("f1-2026: straight_mode"), std::string::npos) << b;
  EXPECT_NE(b.find("active_aero = false"), std::string::npos) << b;
}

// A free-fuel lap of a 2.4 km oval that must charge the store by 1.5 MJ from 2.5 MJ: the
// recharge stays within 8.5 MJ, the store within its 4 MJ window and the deploy within the
// taper, the limits the rules give the lap.
TEST(Car2026, ShortLapKeepsRechargeWindowAndTaper) {
  engine::LapProblem p;
  p.track = lap_fixtures::oval_track(900.0, 60.0, 15.0);
  p.track.straight_mode_zones = {{100.0, 800.0}};
  p.car = car_2026();
  p.rules = rules_2026();
  p.mass_kg = 780.0;
  p.model.fuel_energy = false;
  p.battery_init_j = 2.5e6;
  p.battery_delta_j = 1.5e6;
  p.variant.battery_path_bounds = true;
  const auto s = engine::solve_lap(p, engine::LapOptions{});
  ASSERT_TRUE(s.converged()) << s.reason;
  EXPECT_LE(s.energy.k_to_es_j, 8.5e6 + 1e3);
  const auto& t = s.trajectory;
  const auto [lo, hi] = std::minmax_element(t.e_b_j.begin(), t.e_b_j.end());
  EXPECT_GE(*lo, -1e3);
  EXPECT_LE(*hi, 4e6 + 1e3);
  double above = -1e30;
  for (std::size_t i = 0; i < t.v_mps.size(); ++i) {
    const double v = 0.5 * (t.v_mps[i] + t.v_mps[(i + 1) % t.v_mps.size()]);
    const double dc =
        engine::physics::with_quadratic_loss(p.car.alpha_k_per_w, std::max(0.0, t.p_k_w[i]));
    above = std::max(above, dc - engine::physics::deploy_taper_limit_w(p.rules, v));
  }
  EXPECT_LT(above, 2e3) << "W of deploy above the taper";
}

// "overtake": true and --overtake are one member of the request: it reaches the lap problem
// (and its document), raises the recharge limit by the bonus, and is refused, naming the
// member, under rules without an Overtake curve.
TEST(Car2026, OvertakeRoundTripsThroughTheRequest) {
  const auto body = nlohmann::json{{"track", "bahrain"},
                                   {"car", "f1-2026"},
                                   {"regulations", "f1-2026"},
                                   {"fuel_mj", "free"},
                                   {"overtake", true}};
  api::LapRequest req = api::lap_request_from_json(body, "body");
  EXPECT_TRUE(req.overtake);
  EXPECT_FALSE(api::lap_request_from_json({{"track", "bahrain"}}, "body").overtake);
  const api::ResolvedLap lap = api::resolve_lap(req);
  EXPECT_TRUE(lap.problem.overtake);
  EXPECT_EQ(lap.parameters.at("overtake"), true);
  EXPECT_NEAR(engine::recharge_max_of_lap_j(lap.problem.rules, lap.problem.overtake), 9.0e6, 1e-6);
  EXPECT_NEAR(engine::recharge_max_of_lap_j(lap.problem.rules, false), 8.5e6, 1e-6);

  req.car = "f1-2021";
  req.regulations = "f1-2014-2021";
  const std::string refused = refused_fields([&] { api::resolve_lap(req); });
  EXPECT_NE(refused.find("body: overtake"), std::string::npos) << refused;
  EXPECT_NE(refused.find("no Overtake curve"), std::string::npos) << refused;
  EXPECT_NE(refused_fields([&] {
              api::lap_request_from_json({{"track", "bahrain"}, {"overtake", 1}}, "body");
            }).find("overtake"),
            std::string::npos);
}

}  // namespace
}  // namespace pitwall
