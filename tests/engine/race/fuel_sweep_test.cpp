// The fuel-load sweep (§VI-D, Fig. 13) on an analytic map whose race time as a function of the
// fuel load is known in closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/model/error.hpp"
#include "engine/race/fuel_sweep.hpp"
#include "engine/race/race_limits.hpp"
#include "race_fixtures.hpp"

namespace pitwall::engine {
namespace {

using test::kH;
using test::QuadraticModel;

// Race time at fuel load m_f when the budget binds (closed form of race_fixtures.hpp).
double closed_form_race_time(const QuadraticModel& q, int n, double m_f, double m_car) {
  const std::vector<double> f = test::quadratic_optimal_fuel(q, n, m_f * kH, kH);
  const double b = -4e6 / n;
  double t = 0.0, m = m_car + m_f;
  for (int i = 0; i < n; ++i) {
    t += q.t0 + 0.5 * q.beta * std::pow(f[i] - q.c_f, 2) + 0.5 * q.delta * std::pow(b - q.c_b, 2) +
         q.sigma * (m - 750.0);
    m -= f[i] / kH;
  }
  return t;
}

TEST(FuelSweep, FindsTheClosedFormOptimalFuelLoadToATenthOfAKilogram) {
  auto q = std::make_shared<QuadraticModel>();
  const RaceProblem base = test::quadratic_problem(q);
  // Golden section on the closed form, to 1e-6 kg.
  double a = 90.0, b = 125.0;
  while (b - a > 1e-6) {
    const double c = a + (b - a) / 3, d = b - (b - a) / 3;
    if (closed_form_race_time(*q, 57, c, 752.0) < closed_form_race_time(*q, 57, d, 752.0))
      b = d;
    else
      a = c;
  }
  const double expected = 0.5 * (a + b);
  ASSERT_GT(expected, 100.0);
  ASSERT_LT(expected, 118.0);

  const FuelSweepResult r = sweep_fuel_load(base, {90.0, 130.0, 21, true, 0.1});
  ASSERT_EQ(r.points.size(), 21u);
  for (const FuelSweepPoint& p : r.points) {
    ASSERT_TRUE(std::isfinite(p.race_time_s)) << p.fuel_load_kg;
    // Each point is Problem 1's optimum: on the closed form while the budget binds.
    if (p.fuel_load_kg <= expected) {  // (about 2 kg more and the budget stops binding)
      EXPECT_NEAR(p.race_time_s, closed_form_race_time(*q, 57, p.fuel_load_kg, 752.0), 1e-6);
    }
  }
  EXPECT_FALSE(r.optimum_at_edge);
  EXPECT_NEAR(r.optimal_fuel_load_kg, expected, 0.1);
  EXPECT_TRUE(r.optimum.ok());
  EXPECT_NEAR(r.optimum.plan.race_time_s, r.optimal_race_time_s, 1e-6);
  // Heavier than optimal costs race time; lighter too (Fig. 13).
  EXPECT_GT(r.points.front().race_time_s, r.optimal_race_time_s);
  EXPECT_GT(r.points.back().race_time_s, r.optimal_race_time_s);
}

TEST(FuelSweep, FuelLoadsTooSmallToFinishArePointsNotErrors) {
  auto q = std::make_shared<QuadraticModel>();
  const RaceProblem base = test::quadratic_problem(q, 57);
  const FuelSweepResult r = sweep_fuel_load(base, {40.0, 60.0, 5, false, 0.1});
  const double minimum = 57 * 0.5 * test::kNominalFuel / kH;  // 49.875 kg
  EXPECT_NEAR(r.minimum_fuel_load_kg, minimum, 1e-9);
  ASSERT_EQ(r.points.size(), 5u);
  EXPECT_EQ(r.points[0].status, RaceStatus::kInfeasible);  // 40 kg
  EXPECT_EQ(r.points[1].status, RaceStatus::kInfeasible);  // 45 kg
  EXPECT_TRUE(std::isnan(r.points[1].race_time_s));
  EXPECT_TRUE(r.points[2].status == RaceStatus::kOptimal);  // 50 kg
  EXPECT_TRUE(std::isfinite(r.optimal_fuel_load_kg));
}

TEST(FuelSweep, BadRangesNameTheField) {
  auto q = std::make_shared<QuadraticModel>();
  const RaceProblem base = test::quadratic_problem(q, 5);
  auto field_of = [&](FuelSweepOptions o) {
    try {
      sweep_fuel_load(base, o);
    } catch (const InputError& e) {
      return e.problems().front().field;
    }
    return std::string("no error");
  };
  EXPECT_EQ(field_of({10.0, 5.0, 21, true, 0.1}), "sweep.fuel_max_kg");
  EXPECT_EQ(field_of({-1.0, 5.0, 21, true, 0.1}), "sweep.fuel_min_kg");
  EXPECT_EQ(field_of({5.0, 10.0, 1, true, 0.1}), "sweep.points");
  EXPECT_EQ(field_of({5.0, 10.0, kSweepPointsMax + 1, true, 0.1}), "sweep.points");
  EXPECT_EQ(field_of({5.0, 10.0, 5, true, 0.0}), "sweep.refine_tolerance_kg");
  EXPECT_EQ(field_of({5.0, 200.0, 5, true, 0.1}), "sweep.fuel_max_kg");  // above the mass range
}

}  // namespace
}  // namespace pitwall::engine
