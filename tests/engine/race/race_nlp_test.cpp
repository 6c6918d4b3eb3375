// Problem 1 on analytic lap-time models: the known optimum is found, (3)-(13) hold, the KKT
// residuals are small, the derivatives pass Ipopt's checker, warm starts reproduce the optimum.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "engine/model/error.hpp"
#include "engine/race/race_solver.hpp"
#include "race_fixtures.hpp"

namespace pitwall::engine {
namespace {

using test::kH;
using test::kNominalFuel;
using test::QuadraticModel;

std::shared_ptr<QuadraticModel> quadratic() {
  return std::make_shared<QuadraticModel>();
}

// (3)-(13) on a plan, to `tol` J / kg.
void expect_constraints(const RaceProblem& p, const RacePlan& plan, double tol_j) {
  ASSERT_EQ(plan.laps.size(), p.laps.size());
  const double e_b0 = p.initial_battery_or_full_j();
  EXPECT_NEAR(plan.laps[0].fuel_used_j, p.initial_fuel_used_j, tol_j);      // (5)
  EXPECT_NEAR(plan.laps[0].battery_j, e_b0, tol_j);                         // (8)
  EXPECT_NEAR(plan.laps[0].mass_kg, p.car_mass_kg + p.fuel_load_kg, 1e-9);  // (13)
  for (std::size_t i = 0; i < plan.laps.size(); ++i) {
    const PlanLap& l = plan.laps[i];
    const double ef_next =
        i + 1 < plan.laps.size() ? plan.laps[i + 1].fuel_used_j : plan.final_fuel_used_j;
    const double eb_next =
        i + 1 < plan.laps.size() ? plan.laps[i + 1].battery_j : plan.final_battery_j;
    const double m_next = i + 1 < plan.laps.size() ? plan.laps[i + 1].mass_kg : plan.final_mass_kg;
    EXPECT_NEAR(ef_next, l.fuel_used_j + l.fuel_j, tol_j) << "(3) lap " << l.lap;
    EXPECT_GE(l.fuel_j, 0.0) << "(4) lap " << l.lap;
    EXPECT_NEAR(eb_next, l.battery_j + l.battery_delta_j, tol_j) << "(7) lap " << l.lap;
    EXPECT_GE(l.battery_j, -tol_j) << "(10) lap " << l.lap;
    EXPECT_LE(l.battery_j, p.battery_window_j + tol_j) << "(11) lap " << l.lap;
    EXPECT_NEAR(m_next, l.mass_kg - l.fuel_j / p.h_lhv_j_per_kg, tol_j / p.h_lhv_j_per_kg)
        << "(12) lap " << l.lap;
    EXPECT_TRUE(l.in_range) << "lap " << l.lap;
  }
  EXPECT_LE(plan.final_fuel_used_j, p.fuel_load_kg * p.h_lhv_j_per_kg + tol_j);   // (6)
  EXPECT_GE(plan.final_battery_j, std::max(0.0, p.final_battery_min_j) - tol_j);  // (9)
}

TEST(RaceNlp, SeparableConvexMapFindsTheClosedFormOptimum) {
  auto q = quadratic();
  const RaceProblem p = test::quadratic_problem(q);
  const RaceSolution s = solve_race(p);
  ASSERT_EQ(s.status, RaceStatus::kOptimal) << s.reason;
  const std::vector<double> f = test::quadratic_optimal_fuel(*q, 57, p.fuel_load_kg * kH, kH);
  for (int i = 0; i < 57; ++i) {
    EXPECT_NEAR(s.plan.laps[i].fuel_j, f[i], 100.0) << "lap " << i + 1;  // 100 J of ~77 MJ
    EXPECT_NEAR(s.plan.laps[i].battery_delta_j, -4e6 / 57, 100.0) << "lap " << i + 1;
  }
  // Fuel is front-loaded (a lighter car sooner), all of it is used, the battery ends empty.
  EXPECT_GT(s.plan.laps.front().fuel_j, s.plan.laps.back().fuel_j + 1e6);
  EXPECT_NEAR(s.plan.final_fuel_used_j, p.fuel_load_kg * kH, 1.0);
  EXPECT_NEAR(s.plan.final_battery_j, 0.0, 1.0);
  // The objective equals the sum of the model's lap times at the plan (65) tight.
  EXPECT_NEAR(s.diagnostics.objective_s, s.plan.race_time_s, 1e-6);
  EXPECT_LT(s.diagnostics.epigraph_gap_s, 1e-6);
  expect_constraints(p, s.plan, 1e-3);
}

TEST(RaceNlp, KinkedMapStopsAtTheKinkWhenFuelIsPlentiful) {
  auto q = quadratic();
  q->kink = true;
  const RaceProblem p = test::quadratic_problem(q, 57, 110.0);
  const RaceSolution s = solve_race(p);
  ASSERT_EQ(s.status, RaceStatus::kOptimal) << s.reason;
  // Left of the kink the lap time still falls with fuel (and burning it lightens the car);
  // right of it the rising branch (58) costs more than both gain: every lap sits at the kink.
  for (const PlanLap& l : s.plan.laps) EXPECT_NEAR(l.fuel_j, q->k_f, 1e3) << "lap " << l.lap;
  EXPECT_GT(s.plan.fuel_left_kg, 1.0);  // (6) not binding
  expect_constraints(p, s.plan, 1e-3);
}

TEST(RaceNlp, KktResidualsAreSmall) {
  auto q = quadratic();
  q->kink = true;
  q->lower_correction = true;
  RaceProblem p = test::quadratic_problem(q);
  const RaceSolution s = solve_race(p);
  ASSERT_EQ(s.status, RaceStatus::kOptimal) << s.reason;
  const RaceKkt k = race_kkt_residuals(p, s);
  EXPECT_LT(k.stationarity, 1e-6);
  EXPECT_LT(k.primal, 1e-8);
  EXPECT_LT(k.complementarity, 1e-6);
  EXPECT_LT(k.dual_sign, 1e-9);
  EXPECT_LT(s.diagnostics.dual_infeasibility, 1e-6);
  EXPECT_LT(s.diagnostics.constraint_violation, 1e-8);
  // The lower-battery correction keeps the battery off the bottom of the window until late.
  EXPECT_GT(s.plan.laps[40].battery_j, q->e_thr - 1e3);
  expect_constraints(p, s.plan, 1e-3);
}

TEST(RaceNlp, ExactDerivativesPassIpoptsChecker) {
  auto q = quadratic();
  q->kink = true;
  q->lower_correction = true;
  RaceOptions o;
  o.derivative_check = true;
  const RaceSolution s = solve_race(test::quadratic_problem(q, 4, 8.0), o);
  EXPECT_EQ(s.diagnostics.derivative_check_errors, 0) << s.diagnostics.derivative_check_output;
}

TEST(RaceNlp, WarmStartReproducesTheOptimum) {
  auto q = quadratic();
  q->kink = true;
  const RaceProblem p = test::quadratic_problem(q);
  const RaceSolution cold = solve_race(p);
  ASSERT_TRUE(cold.ok());
  const RaceSolution warm = solve_race(p, {}, &cold.warm);
  ASSERT_TRUE(warm.ok()) << warm.reason;
  EXPECT_TRUE(warm.diagnostics.warm_started);
  EXPECT_LE(warm.diagnostics.iterations, cold.diagnostics.iterations);
  EXPECT_NEAR(warm.plan.race_time_s, cold.plan.race_time_s, 1e-6);
  for (int i = 0; i < 57; ++i) EXPECT_NEAR(warm.plan.laps[i].fuel_j, cold.plan.laps[i].fuel_j, 1e3);
}

TEST(RaceNlp, ForcedAllocationsAreHonoured) {
  auto q = quadratic();
  RaceProblem p = test::quadratic_problem(q);
  p.laps[44].fixed_battery_delta_j = -1.5e6;
  p.laps[44].fixed_fuel_j = 1.2 * kNominalFuel;
  const RaceSolution s = solve_race(p);
  ASSERT_TRUE(s.ok()) << s.reason;
  EXPECT_DOUBLE_EQ(s.plan.laps[44].battery_delta_j, -1.5e6);
  EXPECT_DOUBLE_EQ(s.plan.laps[44].fuel_j, 1.2 * kNominalFuel);
  EXPECT_TRUE(s.plan.laps[44].forced);
  expect_constraints(p, s.plan, 1e-3);
}

}  // namespace
}  // namespace pitwall::engine

namespace pitwall::engine {
namespace {

TEST(RaceNlp, TooLittleFuelIsReportedWithTheMinimumNeeded) {
  auto q = std::make_shared<test::QuadraticModel>();
  // The map's least fuel per lap is 0.5 x 77 MJ: 57 laps need 49.875 kg at 44 MJ/kg.
  const RaceProblem p = test::quadratic_problem(q, 57, 40.0);
  const RaceSolution s = solve_race(p);
  EXPECT_EQ(s.status, RaceStatus::kInfeasible);
  EXPECT_NE(s.binding_constraint.find("(6)"), std::string::npos) << s.binding_constraint;
  EXPECT_NEAR(s.minimum_fuel_load_kg, 57 * 0.5 * test::kNominalFuel / test::kH, 1e-9);
  EXPECT_NE(s.reason.find("49.875 kg"), std::string::npos) << s.reason;
  EXPECT_TRUE(s.plan.laps.empty());  // never returned as if it were a plan
  // At the minimum it solves, every lap at the map's least fuel.
  const RaceSolution at_min = solve_race(test::quadratic_problem(q, 57, s.minimum_fuel_load_kg));
  ASSERT_TRUE(at_min.ok()) << at_min.reason;
  for (const PlanLap& l : at_min.plan.laps) EXPECT_NEAR(l.fuel_j, 0.5 * test::kNominalFuel, 1.0);
}

TEST(RaceNlp, UnreachableFinalBatteryNamesTheConstraint) {
  auto q = std::make_shared<test::QuadraticModel>();
  RaceProblem p = test::quadratic_problem(q, 3);
  p.initial_battery_j = 0.5e6;
  for (auto& l : p.laps) l.fixed_battery_delta_j = 0.1e6;
  p.final_battery_min_j = 1e6;  // at most 0.8 MJ reachable
  const RaceSolution s = solve_race(p);
  EXPECT_EQ(s.status, RaceStatus::kInfeasible);
  EXPECT_NE(s.binding_constraint.find("(9)"), std::string::npos) << s.binding_constraint;
}

TEST(RaceNlp, BadInputIsAnInputErrorNamingTheField) {
  auto q = std::make_shared<test::QuadraticModel>();
  auto field_of = [](const RaceProblem& p) {
    try {
      solve_race(p);
    } catch (const InputError& e) {
      return e.problems().front().field;
    }
    return std::string("no error");
  };
  RaceProblem p = test::quadratic_problem(q, 5);
  p.laps[2].model.reset();
  EXPECT_EQ(field_of(p), "laps[2].model");
  p = test::quadratic_problem(q, 5);
  p.laps.clear();
  EXPECT_EQ(field_of(p), "laps");
  p = test::quadratic_problem(q, 5);
  p.fuel_load_max_kg = 90.0;
  EXPECT_EQ(field_of(p), "fuel_load_kg");
  p = test::quadratic_problem(q, 5, 200.0);  // 952 kg: above the map's mass range
  EXPECT_EQ(field_of(p), "fuel_load_kg");
  p = test::quadratic_problem(q, 5);
  p.initial_battery_j = 4.5e6;
  EXPECT_EQ(field_of(p), "initial_battery_j");
  p = test::quadratic_problem(q, 5);
  p.laps[1].fixed_fuel_j = 2.0 * test::kNominalFuel;
  EXPECT_EQ(field_of(p), "laps[1].fixed_fuel_j");
  p = test::quadratic_problem(q, 5);
  p.h_lhv_j_per_kg = 0.0;
  EXPECT_EQ(field_of(p), "h_lhv_j_per_kg");
}

}  // namespace
}  // namespace pitwall::engine
