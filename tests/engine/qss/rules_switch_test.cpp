// The regulation switches: a 2026-style rule set (energy-flow fuel limit, no MGU-H, 350 kW DC
// MGU-K with a speed taper) changes the QSS through data alone.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "engine/qss/qss.hpp"
#include "qss_test_util.hpp"

namespace pitwall::rules_switch_test {
namespace {

constexpr double kMass = 820.0;

engine::Car car_2026() {
  engine::Car c = test::public_car();
  c.name = "2026 test car";
  c.mass_car_kg = 768.0;
  c.has_mgu_h = false;
  c.mgu_k_power_max_w = 350e3;
  return c;
}

// 2026 C5.2.8(i), at the DC side: 350 kW to 290 km/h, 1800 - 5 v down to 100 kW at 340 km/h,
// then 6900 - 20 v to zero at 345 km/h (v in km/h, P in kW).
double taper_dc_w(double v_mps) {
  const double kph = v_mps * 3.6;
  const double kw =
      kph < 340.0 ? std::min(350.0, 1800.0 - 5.0 * kph) : std::max(0.0, 6900.0 - 20.0 * kph);
  return kw * 1e3;
}

// Shaft power whose DC draw alpha P^2 + P equals dc (31).
double shaft_w(double alpha, double dc) {
  return (-1.0 + std::sqrt(1.0 + 4.0 * alpha * dc)) / (2.0 * alpha);
}

TEST(QssRules2026, TopSpeedFollowsTheDeployTaper) {
  const engine::Car car = car_2026();
  const auto rules = api::resolve_regulations("f1-2026", "regulations");
  const double p_e = car.eta_e_wg_open * 3000e6 / 3600.0 - car.p_e0_w;  // 833 kW of fuel
  auto surplus = [&](double v) {
    const double p = car.c_s * (p_e + shaft_w(car.alpha_k_per_w, taper_dc_w(v)));
    return p / v - car.cd0_kg_per_m * v * v - car.c_roll * kMass * car.gravity_mps2;
  };
  double lo = 50.0, hi = 120.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (surplus(mid) > 0.0 ? lo : hi) = mid;
  }
  const auto track = test::uniform_track("straight", 5000.0, 0.0);
  const auto r = engine::simulate_qss(track, car, rules, {kMass, {}, 2.0});
  EXPECT_NEAR(r.top_speed_mps, lo, 1e-6 * lo);
  // Inside the taper: past 290 km/h, where the full 350 kW would be allowed.
  EXPECT_GT(r.top_speed_mps * 3.6, 290.0);
  EXPECT_LT(r.top_speed_mps * 3.6, 340.0);
  EXPECT_NEAR(r.fuel_power_max_w, 3000e6 / 3600.0, 1e-6);
  EXPECT_EQ(r.mgu_h_j, 0.0);
}

// Active aero (B7.1) in the QSS lap, as in the lap NLP: on a straight that is one activation
// zone the top speed is the force balance with the Straight-Mode drag; without the zone, or for
// a car without a Straight Mode, with the car's own drag.
TEST(QssRules2026, StraightModeLowersTheDragInItsZones) {
  engine::Car car = car_2026();
  car.has_straight_mode = true;
  car.straight_mode.drag_factor = 0.6;
  car.straight_mode.downforce_factor = 0.7;
  const auto rules = api::resolve_regulations("f1-2026", "regulations");
  const double p_e = car.eta_e_wg_open * 3000e6 / 3600.0 - car.p_e0_w;
  auto top_speed = [&](double drag_factor) {
    auto surplus = [&](double v) {
      const double p = car.c_s * (p_e + shaft_w(car.alpha_k_per_w, taper_dc_w(v)));
      return p / v - drag_factor * car.cd0_kg_per_m * v * v - car.c_roll * kMass * car.gravity_mps2;
    };
    double lo = 50.0, hi = 120.0;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (surplus(mid) > 0.0 ? lo : hi) = mid;
    }
    return lo;
  };
  auto track = test::uniform_track("straight", 5000.0, 0.0);
  const auto corner_mode = engine::simulate_qss(track, car, rules, {kMass, {}, 2.0});
  EXPECT_NEAR(corner_mode.top_speed_mps, top_speed(1.0), 1e-6 * top_speed(1.0));
  track.straight_mode_zones = {{0.0, 5000.0}};
  const auto straight_mode = engine::simulate_qss(track, car, rules, {kMass, {}, 2.0});
  EXPECT_NEAR(straight_mode.top_speed_mps, top_speed(0.6), 1e-6 * top_speed(0.6));
  EXPECT_GT(straight_mode.top_speed_mps, corner_mode.top_speed_mps + 1.0);
  car.has_straight_mode = false;  // a car without movable wings runs its own aero everywhere
  const auto fixed_wings = engine::simulate_qss(track, car, rules, {kMass, {}, 2.0});
  EXPECT_EQ(fixed_wings.top_speed_mps, corner_mode.top_speed_mps);
}

TEST(QssRules2026, DeployAndHarvestLimitsAreMeasuredAtDc) {
  engine::Car car = car_2026();
  car.mgu_k_power_max_w = 500e3;  // hardware above the rule, so the rule binds
  const auto rules = api::resolve_regulations("f1-2026", "regulations");
  const auto track = test::uniform_track("straight", 3000.0, 0.0);
  engine::QssOptions options{kMass, std::vector<double>(track.size(), 1e9), 2.0};
  options.speed_cap_mps[0] = 20.0;
  const auto r = engine::simulate_qss(track, car, rules, options);
  const double deploy_max = *std::max_element(r.p_k_w.begin(), r.p_k_w.end());
  const double harvest_max = -*std::min_element(r.p_k_w.begin(), r.p_k_w.end());
  EXPECT_NEAR(car.alpha_k_per_w * deploy_max * deploy_max + deploy_max, 350e3, 1e-3);
  EXPECT_NEAR(-car.alpha_k_per_w * harvest_max * harvest_max + harvest_max, 350e3, 1e-3);
}

TEST(QssRulesSwitch, MguHRunsOnlyWhereTheRulesAllowIt) {
  // A car whose engine prefers the closed waste-gate, so the MGU-H harvests at full power.
  engine::Car car = test::public_car();
  car.eta_e_wg_closed = 0.52;
  auto allowed = test::hybrid_rules();
  auto banned = allowed;
  banned.name = "no-mgu-h";
  banned.mgu_h_allowed = false;
  const auto track = test::uniform_track("straight", 2000.0, 0.0);
  engine::QssOptions options{kMass, std::vector<double>(track.size(), 1e9), 2.0};
  options.speed_cap_mps[0] = 30.0;
  const auto with_h = engine::simulate_qss(track, car, allowed, options);
  const auto without_h = engine::simulate_qss(track, car, banned, options);
  EXPECT_EQ(with_h.r_wg, 0.0);
  // (29) and (32): P_h = eta_h(0) P_f, DC harvest = -(alpha_h P_h^2 + P_h), integrated
  // over the steps (powers are step means).
  double expected = 0.0;
  const std::size_t n = with_h.v_mps.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    const double dt = (j == 0 ? with_h.lap_time_s : with_h.t_s[j]) - with_h.t_s[i];
    auto dc = [&](std::size_t k) {
      const double p_h = car.eta_h_wg_closed * with_h.p_f_w[k];
      return -(car.alpha_h_per_w * p_h * p_h + p_h);
    };
    expected += dc(i) * dt;
  }
  EXPECT_GT(with_h.mgu_h_j, 0.5e6);
  EXPECT_NEAR(with_h.mgu_h_j, expected, 1e-6 * expected);
  EXPECT_EQ(without_h.mgu_h_j, 0.0);
  ASSERT_EQ(without_h.notes.size(), 1u);
  EXPECT_NE(without_h.notes[0].find("no-mgu-h"), std::string::npos);
  // The MGU-H does not drive the wheels in this model: same lap either way.
  EXPECT_DOUBLE_EQ(with_h.lap_time_s, without_h.lap_time_s);
}

}  // namespace
}  // namespace pitwall::rules_switch_test
