// Problem 1 on a fitted lap-time map (engine/map's synthetic surface and fit): the adapter
// returns the map's pieces, the plan satisfies (3)-(13) inside the map's ranges, and no
// feasible exchange of energy between laps makes it faster (local optimality).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/map/map_fit.hpp"
#include "engine/map/rng.hpp"
#include "engine/map/synthetic.hpp"
#include "engine/race/race_plan.hpp"
#include "engine/race/race_solver.hpp"

namespace pitwall::engine {
namespace {

const MapFit& fitted() {
  static const MapFit fit = [] {
    return fit_lap_time_map(synthetic_points(SyntheticSurface{}, compact_grid()), MapFitOptions{});
  }();
  return fit;
}

const LapTimeModelPtr& model() {
  static const LapTimeModelPtr m = make_map_model(fitted().map);
  return m;
}

RaceProblem bahrain_like(int laps = 57) {
  RaceProblem p;
  p.laps.assign(laps, RaceLap{model(), LapKind::kNormal, {}, {}});
  p.fuel_load_kg = 100.0;
  p.car_mass_kg = 700.0;
  p.h_lhv_j_per_kg = 43.5e6;
  return p;
}

const RaceSolution& solved() {
  static const RaceSolution s = solve_race(bahrain_like());
  return s;
}

void expect_same_piece(const PieceEval& a, const PieceEval& b, const char* name) {
  EXPECT_NEAR(a.value, b.value, 1e-9 * std::abs(b.value) + 1e-12) << name;
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(a.gradient(i), b.gradient(i), 1e-9 * std::abs(b.gradient(i)) + 1e-20) << name;
    for (int j = 0; j < 4; ++j)
      EXPECT_NEAR(a.hessian(i, j), b.hessian(i, j), 1e-8 * std::abs(b.hessian(i, j)) + 1e-26)
          << name << " " << i << j;
  }
}

TEST(RaceOnFittedMap, AdapterReturnsTheMapsPieces) {
  const LapTimeMap& map = fitted().map;
  ASSERT_TRUE(map.lower.enabled && map.upper.enabled);
  FitRng rng(5);
  LapPieces p;
  for (int k = 0; k < 10; ++k) {
    const MapInput in{rng.uniform(0.85, 1.08) * 75e6, rng.uniform(-1.8e6, 1.8e6),
                      rng.uniform(710, 790), rng.uniform(0.0, 4e6)};
    model()->evaluate(in, p);
    const MapEval e = evaluate_map(map, in);
    ASSERT_EQ(p.nominal_count, 2);
    ASSERT_EQ(p.correction_count, 2);
    expect_same_piece(p.nominal[0], e.n1, "N1");
    expect_same_piece(p.nominal[1], e.n2, "N2");
    expect_same_piece(p.correction[0], e.lower, "lower");
    expect_same_piece(p.correction[1], e.upper, "upper");
    EXPECT_NEAR(p.lap_time_s(), e.lap_time_s, 1e-9);
  }
}

TEST(RaceOnFittedMap, PlanSatisfiesTheConstraintsInsideTheMapRanges) {
  const RaceSolution& s = solved();
  ASSERT_TRUE(s.ok()) << s.reason;
  const RaceProblem p = bahrain_like();
  const MapRanges& r = fitted().map.ranges;
  double prev_ef = 0.0, prev_eb = 4e6, prev_m = 800.0;
  for (const PlanLap& l : s.plan.laps) {
    EXPECT_TRUE(l.in_range) << "lap " << l.lap;
    EXPECT_GE(l.fuel_j, r.fuel_j.min);
    EXPECT_LE(l.fuel_j, r.fuel_j.max);
    EXPECT_GE(l.mass_kg, r.mass_kg.min);
    EXPECT_GE(l.battery_j, 0.0);
    EXPECT_LE(l.battery_j, 4e6);
    EXPECT_NEAR(l.fuel_used_j, prev_ef, 1e-3);
    EXPECT_NEAR(l.battery_j, prev_eb, 1e-3);
    EXPECT_NEAR(l.mass_kg, prev_m, 1e-9);
    prev_ef = l.fuel_used_j + l.fuel_j;
    prev_eb = l.battery_j + l.battery_delta_j;
    prev_m = l.mass_kg - l.fuel_j / p.h_lhv_j_per_kg;
  }
  EXPECT_LE(s.plan.final_fuel_used_j, 100.0 * 43.5e6 + 1e-3);
  EXPECT_GE(s.plan.final_battery_j, -1e-3);
  const RaceKkt k = race_kkt_residuals(p, s);
  EXPECT_LT(k.stationarity, 1e-6);
  EXPECT_LT(k.primal, 1e-8);
  EXPECT_LT(k.complementarity, 1e-6);
}

TEST(RaceOnFittedMap, NoFeasibleEnergyExchangeBetweenLapsIsFaster) {
  const RaceSolution& s = solved();
  ASSERT_TRUE(s.ok()) << s.reason;
  const RaceProblem p = bahrain_like();
  std::vector<Allocation> base(57);
  for (int i = 0; i < 57; ++i) base[i] = {s.plan.laps[i].fuel_j, s.plan.laps[i].battery_delta_j};
  const double t0 = evaluate_plan(p, base).race_time_s;
  EXPECT_NEAR(t0, s.plan.race_time_s, 1e-6);
  FitRng rng(9);
  int tried = 0;
  for (int k = 0; k < 200 && tried < 60; ++k) {
    const int i = static_cast<int>(rng.uniform(0, 57)), j = static_cast<int>(rng.uniform(0, 57));
    if (i == j) continue;
    std::vector<Allocation> a = base;
    const bool fuel = k % 2 == 0;
    const double d = fuel ? 0.2e6 : 0.05e6;  // 0.3 % of a lap's fuel, 1 % of the battery
    (fuel ? a[i].fuel_j : a[i].battery_delta_j) += d;
    (fuel ? a[j].fuel_j : a[j].battery_delta_j) -= d;
    const RacePlan plan = evaluate_plan(p, a);
    if (!plan.warnings.empty()) continue;  // infeasible exchange (a bound or a map range)
    ++tried;
    EXPECT_GE(plan.race_time_s, t0 - 1e-6)
        << (fuel ? "fuel" : "battery") << " from lap " << j + 1 << " to lap " << i + 1;
  }
  EXPECT_GE(tried, 30);
}

TEST(RaceOnFittedMap, ExactDerivativesPassIpoptsChecker) {
  RaceOptions o;
  o.derivative_check = true;
  RaceProblem p = bahrain_like(4);
  p.fuel_load_kg = 7.0;
  p.car_mass_kg = 780.0;
  p.initial_battery_j = 0.5e6;  // near the lower bound: the lower correction is active
  const RaceSolution s = solve_race(p, o);
  EXPECT_EQ(s.diagnostics.derivative_check_errors, 0) << s.diagnostics.derivative_check_output;
}

TEST(RaceOnFittedMap, OptimalBeatsTheHeuristicLikeThePaper) {
  const RaceSolution& s = solved();
  ASSERT_TRUE(s.ok());
  const RacePlan h = heuristic_plan(bahrain_like());
  const PlanComparison c = compare_plans(s.plan, h);
  EXPECT_GT(c.total_s, 0.5);  // the paper: > 2 s on Bahrain
  // Fuel front-loaded: the optimal car is lighter mid-race (Fig. 12).
  EXPECT_GT(c.mass_diff_kg[28], 0.5);
  EXPECT_GT(s.plan.laps[0].fuel_j, s.plan.laps[56].fuel_j);
}

}  // namespace
}  // namespace pitwall::engine
