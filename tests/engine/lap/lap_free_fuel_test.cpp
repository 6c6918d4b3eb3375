// The free-fuel lap: (36) E_f(S) = Delta E_f dropped, only the fuel-flow limit (27) binds.
// It must be the fastest lap over all fuel allocations (the kink of Fig. 8), burn exactly the
// fuel at which a fixed-fuel solve gives the same lap, keep (27) at every node, report no fuel
// price, keep the battery and mass sensitivities, and refuse warm starts of the other mode.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "engine/lap/lap_solver.hpp"
#include "engine/model/regulations.hpp"
#include "tests/engine/lap/lap_fixtures.hpp"
#include "tests/engine/lap/sensitivity_check.hpp"

namespace pitwall {
namespace {

using engine::LapProblem;
using engine::LapSolution;

// Sakhir at 5 m: the step where phase 1's early braking regimes cost the free lap 3 ms before
// they were refined (engine/lap/lap_solver.cpp).
LapProblem fixed(double fuel_j = lap_fixtures::kNominalFuelJ) {
  LapProblem p = lap_fixtures::nominal_problem(lap_fixtures::sakhir_track(5.0));
  p.fuel_j = fuel_j;
  return p;
}

LapProblem free_fuel() {
  LapProblem p = fixed();
  p.model.fuel_energy = false;
  p.fuel_j = 0.0;
  return p;
}

const LapSolution& free_solution() {
  static const LapSolution s = engine::solve_lap(free_fuel());
  return s;
}

// Fixed allocations on both branches of Fig. 8: fuel-limited, nominal (just left of the kink)
// and just right of it, where races use laps (docs/lap-solver.md, "Which laps races use").
TEST(FreeFuel, IsNoSlowerThanTheLapAtAnyFixedAllocation) {
  const LapSolution& f = free_solution();
  ASSERT_TRUE(f.converged()) << f.reason;
  for (const double extra_j : {-10e6, 0.0, 1e6}) {
    const LapSolution s = engine::solve_lap(fixed(lap_fixtures::kNominalFuelJ + extra_j));
    ASSERT_TRUE(s.converged()) << s.reason;
    EXPECT_LE(f.lap_time_s, s.lap_time_s + 1e-4) << "fixed at +" << extra_j / 1e6 << " MJ";
  }
}

TEST(FreeFuel, BurnsTheFuelAtWhichTheFixedLapIsTheSame) {
  const LapSolution& f = free_solution();
  ASSERT_TRUE(f.converged()) << f.reason;
  const LapSolution s = engine::solve_lap(fixed(f.energy.fuel_j));
  ASSERT_TRUE(s.converged()) << s.reason;
  EXPECT_NEAR(s.lap_time_s, f.lap_time_s, 5e-4);
  // The lap time is stationary there: the fuel price of (36) vanishes at the kink.
  EXPECT_NEAR(s.sensitivities.dt_dfuel_s_per_j * 1e6, 0.0, 5e-3);
}

TEST(FreeFuel, KeepsTheFuelFlowLimitAtEveryNode) {
  const LapSolution& f = free_solution();
  ASSERT_TRUE(f.converged()) << f.reason;
  const LapProblem p = free_fuel();
  const double p_f_max = engine::fuel_power_max_w(p.rules, p.car.h_lhv_j_per_kg);
  const auto& pf = f.trajectory.p_f_w;
  ASSERT_EQ(pf.size(), p.track.size());
  for (std::size_t i = 0; i < pf.size(); ++i)
    ASSERT_LE(pf[i], p_f_max * (1.0 + 1e-6) + 1.0) << "node " << i;
  // The flow limit binds: the lap runs at full fuel power somewhere.
  EXPECT_GT(*std::max_element(pf.begin(), pf.end()), p_f_max * (1.0 - 1e-3));
}

TEST(FreeFuel, ReportsNoFuelPriceAndNoFuelResidual) {
  const LapSolution& f = free_solution();
  ASSERT_TRUE(f.converged()) << f.reason;
  EXPECT_TRUE(f.sensitivities.valid);
  EXPECT_FALSE(f.sensitivities.fuel_priced);
  EXPECT_EQ(f.sensitivities.dt_dfuel_s_per_j, 0.0);
  EXPECT_TRUE(std::isnan(f.diagnostics.fuel_residual_j));
  EXPECT_GT(f.energy.fuel_j, 50e6);
  const LapSolution s = engine::solve_lap(fixed());
  EXPECT_TRUE(s.sensitivities.fuel_priced);
  EXPECT_NEAR(s.diagnostics.fuel_residual_j, 0.0, 1.0);
}

// Each quantity has its own relative tolerance: about twice the error measured on this lap, and
// never below what the finite difference itself resolves. Two solves of one problem agree to
// about 1e-5 s, so a central difference over a lap-time change dT is good to about 2e-5 s / dT.
// dT/dE_b: measured 0.061 %, under the 0.073 % that dT = 0.027 s over +-0.1 MJ resolves: twice
// that.
constexpr double kBatteryTolerance = 0.0015;
// dT/dm: measured 0.0004 %, far under the 0.027 % that dT = 0.075 s over +-2 kg resolves: twice
// that.
constexpr double kMassTolerance = 0.0005;

TEST(FreeFuel, BatteryAndMassSensitivitiesMatchFiniteDifferences) {
  const LapSolution& f = free_solution();
  ASSERT_TRUE(f.converged()) << f.reason;
  const double fd_b =
      lap_fixtures::finite_difference(free_fuel(), free_solution().warm_start, 0.1e6,
                                      [](LapProblem& p, double h) { p.battery_delta_j += h; });
  EXPECT_GT(f.sensitivities.dt_dbattery_s_per_j, 0.0);
  EXPECT_LT(lap_fixtures::relative_error("dT/dE_b", f.sensitivities.dt_dbattery_s_per_j, fd_b),
            kBatteryTolerance);
  const double fd_m =
      lap_fixtures::finite_difference(free_fuel(), free_solution().warm_start, 2.0,
                                      [](LapProblem& p, double h) { p.mass_kg += h; });
  EXPECT_GT(f.sensitivities.dt_dmass_s_per_kg, 0.0);
  EXPECT_LT(lap_fixtures::relative_error("dT/dm", f.sensitivities.dt_dmass_s_per_kg, fd_m),
            kMassTolerance);
}

bool ignored(const LapSolution& s) {
  return std::any_of(s.warnings.begin(), s.warnings.end(), [](const std::string& w) {
    return w.find("warm start ignored") != std::string::npos;
  });
}

TEST(FreeFuel, WarmStartsOfTheOtherModeAreIgnoredWithAWarning) {
  const LapSolution& f = free_solution();
  ASSERT_TRUE(f.converged()) << f.reason;
  const LapSolution s = engine::solve_lap(fixed());
  ASSERT_TRUE(s.converged()) << s.reason;

  // (diagnostics.warm_started tells of the final run, which a phase 2 starts from phase 1.)
  const LapSolution f_from_s = engine::solve_lap(free_fuel(), {}, &s.warm_start);
  ASSERT_TRUE(f_from_s.converged()) << f_from_s.reason;
  EXPECT_TRUE(ignored(f_from_s));
  EXPECT_NEAR(f_from_s.lap_time_s, f.lap_time_s, 1e-6);

  const LapSolution s_from_f = engine::solve_lap(fixed(), {}, &f.warm_start);
  ASSERT_TRUE(s_from_f.converged()) << s_from_f.reason;
  EXPECT_TRUE(ignored(s_from_f));
  EXPECT_NEAR(s_from_f.lap_time_s, s.lap_time_s, 1e-6);

  // Within the mode a warm start is taken.
  const LapSolution again = engine::solve_lap(free_fuel(), {}, &f.warm_start);
  ASSERT_TRUE(again.converged()) << again.reason;
  EXPECT_FALSE(ignored(again));
  EXPECT_NEAR(again.lap_time_s, f.lap_time_s, 1e-5);
}

}  // namespace
}  // namespace pitwall
