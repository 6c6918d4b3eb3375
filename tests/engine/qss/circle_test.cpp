// QSS on a circle: the car settles at the cornering speed of the envelope. Without drag that is
// the analytic root of eq. (48) with F_lat from (42); with drag the tyres must also deliver
// F_p = F_d, so the speed is where the ellipse (46) holds with equality.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "engine/qss/qss.hpp"
#include "qss_test_util.hpp"

namespace pitwall {
namespace {

// m v^2 / R = c1 v^2 + c2 v + c3 m / m_nom, solved here independently of the engine.
double eq48_speed(const engine::Car& c, double radius_m, double mass_kg) {
  const double a = mass_kg / radius_m - c.lateral.quadratic_n_s2_per_m2;
  const double b = c.lateral.linear_n_s_per_m;
  const double k = c.lateral.constant_n * mass_kg / c.mass_nominal_kg;
  return (b + std::sqrt(b * b + 4.0 * a * k)) / (2.0 * a);
}

double axis(const engine::EnvelopeAxis& a, double v, double m, double m_nom) {
  return a.quadratic_n_s2_per_m2 * v * v + a.linear_n_s_per_m * v + a.constant_n * m / m_nom;
}

// Steady cornering with drag: (F_d / F_p,max+)^2 + (F_lat / F_lat,max)^2 = 1, by bisection.
double steady_speed_with_drag(const engine::Car& c, double radius_m, double m) {
  auto excess = [&](double v) {
    const double drag =
        (c.cd0_kg_per_m + c.cd1_kg / radius_m) * v * v + c.c_roll * m * c.gravity_mps2;
    const double x = drag / axis(c.traction, v, m, c.mass_nominal_kg);
    const double y = m * v * v / radius_m / axis(c.lateral, v, m, c.mass_nominal_kg);
    return x * x + y * y - 1.0;
  };
  double lo = 1.0, hi = eq48_speed(c, radius_m, m);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (excess(mid) < 0.0 ? lo : hi) = mid;
  }
  return lo;
}

struct CircleCase {
  double radius_m;
  double mass_kg;
};

class QssCircle : public ::testing::TestWithParam<CircleCase> {};

TEST_P(QssCircle, WithoutDragRunsAtTheAnalyticRootOfEq48) {
  const auto [radius, mass] = GetParam();
  engine::Car car = test::public_car();
  car.cd0_kg_per_m = car.cd1_kg = car.c_roll = 0.0;
  const auto track = test::circle(radius);
  const auto r = engine::simulate_qss(track, car, test::hybrid_rules(), {mass, {}, 2.0});
  const double expected = eq48_speed(car, radius, mass);
  for (const double v : r.v_mps) ASSERT_NEAR(v, expected, 1e-9 * expected);
  EXPECT_NEAR(r.lap_time_s, track.length_m / expected, 1e-9 * r.lap_time_s);
  // The whole lap is one corner.
  ASSERT_EQ(r.apexes.size(), 1u);
  EXPECT_NEAR(r.apexes[0].v_mps, expected, 1e-9 * expected);
}

TEST_P(QssCircle, WithDragRunsWhereTheEllipseIsExhausted) {
  const auto [radius, mass] = GetParam();
  const engine::Car car = test::public_car();
  const auto r =
      engine::simulate_qss(test::circle(radius), car, test::hybrid_rules(), {mass, {}, 2.0});
  const double expected = steady_speed_with_drag(car, radius, mass);
  for (const double v : r.v_mps) ASSERT_NEAR(v, expected, 1e-6 * expected);
  // Drag costs a little cornering speed, never gains any.
  EXPECT_LT(expected, eq48_speed(car, radius, mass));
  EXPECT_GT(expected, 0.9 * eq48_speed(car, radius, mass));
  // Grip, not power, limits the car here: the engine runs part-throttle.
  for (const double p : r.p_f_w) EXPECT_LT(p, r.fuel_power_max_w);
  // Steady state: the wheel power equals the drag power, so no friction brake is used.
  for (const double p : r.p_brake_w) EXPECT_EQ(p, 0.0);
}

INSTANTIATE_TEST_SUITE_P(RadiiAndMasses, QssCircle,
                         ::testing::Values(CircleCase{40.0, 760.0}, CircleCase{40.0, 860.0},
                                           CircleCase{150.0, 760.0}, CircleCase{150.0, 860.0}));

TEST(QssCircleMass, HeavierCarCornersSlowerAsEq48Predicts) {
  engine::Car car = test::public_car();
  car.cd0_kg_per_m = car.cd1_kg = car.c_roll = 0.0;
  const auto track = test::circle(80.0);
  const auto light = engine::simulate_qss(track, car, test::hybrid_rules(), {760.0, {}, 2.0});
  const auto heavy = engine::simulate_qss(track, car, test::hybrid_rules(), {860.0, {}, 2.0});
  EXPECT_LT(heavy.v_mps[0], light.v_mps[0]);
  // The weight term of (48) scales with m, so only the aerodynamic terms make mass matter:
  // the ratio follows the analytic roots, not sqrt(m_light / m_heavy).
  EXPECT_NEAR(heavy.v_mps[0] / light.v_mps[0],
              eq48_speed(car, 80.0, 860.0) / eq48_speed(car, 80.0, 760.0), 1e-9);
}

}  // namespace
}  // namespace pitwall
