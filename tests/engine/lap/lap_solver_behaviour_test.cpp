// How the solver behaves: sensitivities against finite differences of two solves, warm starts,
// reproducibility, named statuses for infeasible and invalid input, the one-solve-per-process
// lock, the variants, and tightening of the relaxations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "engine/lap/battery_bounds.hpp"
#include "engine/lap/lap_solver.hpp"
#include "engine/lap/rising_tangent.hpp"
#include "tests/engine/lap/lap_fixtures.hpp"
#include "tests/engine/lap/sensitivity_check.hpp"

namespace pitwall {
namespace {

using engine::LapProblem;
using engine::LapSolution;
using engine::LapStatus;

// Bahrain at 10 m keeps these tests quick; the physics is the same as at 5 m.
LapProblem bahrain(double fuel_j = 65e6) {
  LapProblem p = lap_fixtures::nominal_problem(lap_fixtures::sakhir_track(10.0));
  p.fuel_j = fuel_j;
  return p;
}

const LapSolution& base_solution() {
  static const LapSolution s = engine::solve_lap(bahrain());
  return s;
}

bool has_field(const LapSolution& s, const std::string& field) {
  return std::any_of(s.input_problems.begin(), s.input_problems.end(),
                     [&](const auto& p) { return p.field == field; });
}

// Each quantity has its own relative tolerance: about twice the error measured on this problem
// (Bahrain at 10 m, 65 MJ), and never below what the finite difference itself resolves. Two
// solves of one problem agree to about 1e-5 s (WarmStart below), so a central difference over a
// lap-time change dT is good to about 2e-5 s / dT.
// dT/dE_f: measured 0.064 %; dT = 0.098 s over +-0.25 MJ resolves 0.02 %.
constexpr double kFuelTolerance = 0.0015;
// dT/dE_b: measured 0.053 %; dT = 0.061 s over +-0.1 MJ resolves 0.03 %.
constexpr double kBatteryTolerance = 0.0012;
// dT/dm: measured 0.010 %, under the 0.025 % that dT = 0.079 s over +-2 kg resolves: twice that.
constexpr double kMassTolerance = 0.0005;

TEST(Sensitivities, FuelMatchesFiniteDifference) {
  ASSERT_TRUE(base_solution().converged());
  const double fd = lap_fixtures::finite_difference(bahrain(), base_solution().warm_start, 0.25e6,
                                                    [](LapProblem& p, double h) { p.fuel_j += h; });
  const double mult = base_solution().sensitivities.dt_dfuel_s_per_j;
  EXPECT_LT(mult, 0.0);
  EXPECT_LT(lap_fixtures::relative_error("dT/dE_f", mult, fd), kFuelTolerance);
}

TEST(Sensitivities, BatteryMatchesFiniteDifference) {
  const double fd =
      lap_fixtures::finite_difference(bahrain(), base_solution().warm_start, 0.1e6,
                                      [](LapProblem& p, double h) { p.battery_delta_j += h; });
  const double mult = base_solution().sensitivities.dt_dbattery_s_per_j;
  EXPECT_GT(mult, 0.0);  // charging the store costs time
  EXPECT_LT(lap_fixtures::relative_error("dT/dE_b", mult, fd), kBatteryTolerance);
}

TEST(Sensitivities, MassMatchesFiniteDifference) {
  const double fd = lap_fixtures::finite_difference(
      bahrain(), base_solution().warm_start, 2.0, [](LapProblem& p, double h) { p.mass_kg += h; });
  const double mult = base_solution().sensitivities.dt_dmass_s_per_kg;
  EXPECT_GT(mult, 0.0);
  EXPECT_LT(lap_fixtures::relative_error("dT/dm", mult, fd), kMassTolerance);
}

TEST(WarmStart, ReachesTheSameOptimumInFewerIterations) {
  const LapSolution& cold = base_solution();
  const LapSolution again = engine::solve_lap(bahrain(), {}, &cold.warm_start);
  ASSERT_TRUE(again.converged()) << again.reason;
  EXPECT_TRUE(again.diagnostics.warm_started);
  EXPECT_NEAR(again.lap_time_s, cold.lap_time_s, 1e-5);
  EXPECT_LT(again.diagnostics.iterations, cold.diagnostics.iterations / 2);

  // A changed allocation: the same optimum as a cold solve of it, in fewer iterations.
  const LapProblem more = bahrain(66e6);
  const LapSolution warm = engine::solve_lap(more, {}, &cold.warm_start);
  const LapSolution fresh = engine::solve_lap(more);
  ASSERT_TRUE(warm.converged()) << warm.reason;
  ASSERT_TRUE(fresh.converged()) << fresh.reason;
  EXPECT_NEAR(warm.lap_time_s, fresh.lap_time_s, 1e-4);
  EXPECT_LT(warm.diagnostics.iterations, fresh.diagnostics.iterations);
}

TEST(WarmStart, IsIgnoredWithAWarningWhenTheLayoutDiffers) {
  LapProblem other = bahrain();
  other.variant.battery_path_bounds = true;
  const LapSolution s = engine::solve_lap(other, {}, &base_solution().warm_start);
  EXPECT_TRUE(s.converged()) << s.reason;
  EXPECT_FALSE(s.diagnostics.warm_started);
  EXPECT_FALSE(s.warnings.empty());
}

// Same inputs, same path, same answer. Within one process the BLAS under MUMPS may round
// differently with the alignment of its buffers, so the points agree to ~1e-13, not bitwise.
TEST(Reproducibility, SameInputsGiveTheSameAnswer) {
  const LapSolution again = engine::solve_lap(bahrain());
  EXPECT_NEAR(again.lap_time_s, base_solution().lap_time_s, 1e-9);
  ASSERT_EQ(again.trajectory.v_mps.size(), base_solution().trajectory.v_mps.size());
  for (std::size_t i = 0; i < again.trajectory.v_mps.size(); ++i)
    EXPECT_NEAR(again.trajectory.v_mps[i], base_solution().trajectory.v_mps[i], 1e-9);
  EXPECT_EQ(again.diagnostics.iterations, base_solution().diagnostics.iterations);
}

TEST(Infeasible, TooMuchChargeIsRefusedBeforeIpoptNamingTheLimit) {
  LapProblem p = bahrain();
  p.battery_delta_j = 6e6;
  const LapSolution s = engine::solve_lap(p);
  EXPECT_EQ(s.status, LapStatus::kInfeasible);
  EXPECT_NE(s.reason.find("battery charge"), std::string::npos) << s.reason;
  EXPECT_NE(s.reason.find("MGU-K -> store limit"), std::string::npos) << s.reason;
  EXPECT_EQ(s.diagnostics.iterations, 0);
}

TEST(Infeasible, BatteryWindowIsCheckedWithPathBounds) {
  LapProblem p = bahrain();
  p.variant.battery_path_bounds = true;
  p.battery_init_j = 3.5e6;
  p.battery_delta_j = 1e6;
  const LapSolution s = engine::solve_lap(p);
  EXPECT_EQ(s.status, LapStatus::kInfeasible);
  EXPECT_NE(s.reason.find("(40)-(41)"), std::string::npos) << s.reason;
}

TEST(Infeasible, TooLittleFuelIsReportedWithTheViolatedLimit) {
  // A short oval on which 0.05 MJ cannot keep a periodic lap going (engine drag alone costs
  // more over any lap time the battery balance allows).
  LapProblem p = lap_fixtures::nominal_problem(lap_fixtures::oval_track(100.0, 30.0, 5.0));
  p.fuel_j = 0.05e6;
  const LapSolution s = engine::solve_lap(p);
  EXPECT_EQ(s.status, LapStatus::kInfeasible) << s.reason;
  EXPECT_NE(s.reason.find("infeasible:"), std::string::npos) << s.reason;
  EXPECT_TRUE(s.reason.find("fuel") != std::string::npos ||
              s.reason.find("battery") != std::string::npos)
      << s.reason;
}

TEST(InvalidInput, NamesTheFields) {
  LapProblem p = bahrain();
  p.mass_kg = -1.0;
  p.variant.pit = engine::PitVariant::kInLap;
  p.track.pit_entry_m = -1.0;
  engine::LapOptions o;
  o.max_cpu_time_s = 0.0;
  const LapSolution s = engine::solve_lap(p, o);
  EXPECT_EQ(s.status, LapStatus::kInvalidInput);
  EXPECT_TRUE(has_field(s, "mass_kg")) << s.reason;
  EXPECT_TRUE(has_field(s, "variant.pit")) << s.reason;
  EXPECT_TRUE(has_field(s, "options.max_cpu_time_s")) << s.reason;
  EXPECT_THROW(engine::validate_lap_problem(p), engine::InputError);
  engine::LapOptions bad_rounds;
  bad_rounds.relaxation.free_fuel_refinements = -1;  // 0..10
  ASSERT_EQ(bad_rounds.problems().size(), 1u);
  EXPECT_EQ(bad_rounds.problems().front().field, "relaxation.free_fuel_refinements");
  EXPECT_EQ(bad_rounds.problems().front().limit, "0 <= relaxation.free_fuel_refinements <= 10");
  EXPECT_FALSE(o.IsValid());
  EXPECT_THROW(o.validate(), engine::InputError);
}

TEST(InvalidInput, ShortTrackIsRefused) {
  LapProblem p = bahrain();
  p.track = lap_fixtures::circle_track(10.0, 4);
  const LapSolution s = engine::solve_lap(p);
  EXPECT_EQ(s.status, LapStatus::kInvalidInput);
  EXPECT_TRUE(has_field(s, "track.s_m")) << s.reason;
}

TEST(Concurrency, ASecondSolveWhileOneRunsIsRefused) {
  const engine::IpoptSolveGuard held;  // as if another thread were solving
  ASSERT_TRUE(held.acquired());
  const LapSolution s = engine::solve_lap(bahrain());
  EXPECT_EQ(s.status, LapStatus::kBusy);
  EXPECT_NE(s.reason.find("thread-safe"), std::string::npos);
  const engine::IpoptSolveGuard second;
  EXPECT_FALSE(second.acquired());
}

TEST(Variants, BatteryPathBoundsBindOnlyNearTheTopOfTheWindow) {
  // Fig. 6: Delta E_b = +1 MJ from 1, 2 and 3 MJ: 1 and 2 MJ give the same lap (the path never
  // reaches a bound), 3 MJ hits the 4 MJ bound and is slower.
  auto solve = [](double init_j) {
    LapProblem p = bahrain();
    p.variant.battery_path_bounds = true;
    p.battery_delta_j = 1e6;
    p.battery_init_j = init_j;
    return engine::solve_lap(p);
  };
  const LapSolution a = solve(1e6), b = solve(2e6), c = solve(3e6);
  ASSERT_TRUE(a.converged() && b.converged() && c.converged()) << c.reason;
  EXPECT_NEAR(a.lap_time_s, b.lap_time_s, 1e-3);
  EXPECT_GT(c.lap_time_s, b.lap_time_s + 0.01);
  for (double e : c.trajectory.e_b_j) {
    EXPECT_GE(e, -1e3);
    EXPECT_LE(e, 4e6 + 1e3);
  }
  // Without path bounds the lap is the one of the unbounded store.
  LapProblem free = bahrain();
  free.battery_delta_j = 1e6;
  const LapSolution f = engine::solve_lap(free);
  EXPECT_NEAR(f.lap_time_s, b.lap_time_s, 1e-3);
  // engine/lap/battery_bounds.hpp: the nominal lap is the bounded one wherever its E_b stays in
  // the window (map builds skip those solves): 1 and 2 MJ are inside that range, 3 MJ is not.
  const auto range = engine::inactive_battery_bounds_range(f, free.rules.battery_window_j);
  EXPECT_TRUE(range.contains(1e6) && range.contains(2e6)) << range.lo_j << " " << range.hi_j;
  EXPECT_FALSE(range.contains(3e6)) << range.hi_j;
  EXPECT_NEAR(f.lap_time_s, a.lap_time_s, 1e-3);
}

TEST(Variants, PitLapsKeepThePitLaneSpeedLimit) {
  const LapProblem base = bahrain();
  const double v_pit = base.rules.pit_lane_speed_limit_mps;
  for (auto pit : {engine::PitVariant::kInLap, engine::PitVariant::kOutLap}) {
    LapProblem p = base;
    p.variant.pit = pit;
    const LapSolution s = engine::solve_lap(p);
    ASSERT_TRUE(s.converged()) << s.reason;
    EXPECT_GT(s.lap_time_s, base_solution().lap_time_s + 1.0);
    const auto& t = s.trajectory;
    for (std::size_t i = 0; i < t.s_m.size(); ++i) {
      const bool in_zone = pit == engine::PitVariant::kInLap ? t.s_m[i] >= p.track.pit_entry_m
                                                             : t.s_m[i] <= p.track.pit_exit_m;
      if (in_zone) {
        EXPECT_LE(t.v_mps[i], v_pit + 1e-6) << "s = " << t.s_m[i];
      }
    }
    EXPECT_LE(t.v_mps[0], v_pit + 1e-6);  // s = 0 = S lies in both zones
  }
}

// Tightening the relaxations (MGU-K split penalty x10, brake-balance acceptance /100, Ipopt
// tolerance /100) moves the lap time by less than 1 ms, on the falling branch and on the rising
// branch (84 MJ: more fuel than a full-power lap burns, so fuel is burned against the brakes).
TEST(Relaxation, TighteningMovesTheLapTimeByLessThanOneMillisecond) {
  engine::LapOptions tight;
  tight.relaxation.mgu_k_split_weight_s *= 10.0;
  tight.relaxation.brake_balance_tolerance_w /= 100.0;
  tight.tolerance /= 100.0;
  for (double fuel : {65e6, 84e6}) {
    const LapSolution a = engine::solve_lap(bahrain(fuel));
    const LapSolution b = engine::solve_lap(bahrain(fuel), tight);
    ASSERT_TRUE(a.converged() && b.converged()) << a.reason << " / " << b.reason;
    EXPECT_NEAR(a.lap_time_s, b.lap_time_s, 1e-3) << "fuel " << fuel;
    EXPECT_LE(b.diagnostics.complementarity_max_w, 1.0);
  }
}

TEST(RisingBranch, BurnsSurplusFuelAgainstTheBrakesWithinTheBalance) {
  const LapSolution s = engine::solve_lap(bahrain(84e6));
  ASSERT_TRUE(s.converged()) << s.reason;
  EXPECT_EQ(s.diagnostics.brake_phases, 2);
  EXPECT_GT(s.sensitivities.dt_dfuel_s_per_j, 0.0);  // right of the kink of Fig. 8
  EXPECT_NEAR(s.energy.fuel_j, 84e6, 1e3);
  EXPECT_LE(s.diagnostics.complementarity_max_w, 1.0);
  // Slower than the fuel-limited lap at 65 MJ would be if fuel were free, faster than crawling.
  EXPECT_LT(s.lap_time_s, base_solution().lap_time_s + 5.0);
  // Fuel is burned while braking.
  double burned_braking = 0.0;
  const auto& t = s.trajectory;
  for (std::size_t i = 0; i + 1 < t.s_m.size(); ++i)
    if (t.p_brake_front_w[i] > 1e4) burned_braking += t.p_f_w[i] * (t.t_s[i + 1] - t.t_s[i]);
  EXPECT_GT(burned_braking, 1e6);
}

// The far rising branch (docs/lap-solver.md, "Rising branch"): at 87 MJ the public car's lap
// costs dT/dE_f ~ 1.48 s/MJ, beyond 1 / P_f,max = 0.83 s/MJ, where the lap must slow down to
// burn the fuel. Without the fixed-regime conditioning (LapRelaxation) phase 2 needs ~320
// iterations and ends at 95.3620 s (`lap_bench --step-m 10 --fuel-mj 87 --cold-only
// --max-iter 600 --plain-rising`); with it, it fits the map builder's 250 iterations per run
// and finds a lap at least as fast.
TEST(RisingBranch, FarEndConvergesWithinTheMapBudget) {
  constexpr double kPlainLapS = 95.3620;  // the plain solve's answer (see above)
  engine::LapOptions o;
  o.max_iterations = 250;  // api/map_build.cpp, per run
  const LapSolution s = engine::solve_lap(bahrain(87e6), o);
  ASSERT_TRUE(s.converged()) << s.reason;
  EXPECT_EQ(s.diagnostics.brake_phases, 2);
  const double p_f_max = 100.0 / 3600.0 * lap_fixtures::kLhvJPerKg;  // (27)
  EXPECT_GT(s.sensitivities.dt_dfuel_s_per_j, 1.0 / p_f_max);        // the far branch
  EXPECT_NEAR(s.energy.fuel_j, 87e6, 1e3);
  EXPECT_NEAR(s.energy.battery_delta_j, 0.0, 1e3);
  EXPECT_LE(s.diagnostics.complementarity_max_w, 1.0);
  EXPECT_LE(s.lap_time_s, kPlainLapS + 1e-4);
  // Warm-started from it without the conditioning, the exact-Hessian solver stays there: a KKT
  // point of the same problem.
  engine::LapOptions plain = o;
  plain.relaxation.fixed_regime_convex_hessian = false;
  const LapSolution again = engine::solve_lap(bahrain(87e6), plain, &s.warm_start);
  ASSERT_TRUE(again.converged()) << again.reason;
  EXPECT_NEAR(again.lap_time_s, s.lap_time_s, 1e-3);  // the branch is flat: ~0.2 ms apart
}

// The tangent bound of the rising branch (engine/lap/rising_tangent.hpp): T_0 + slope (ΔE_f -
// ΔE_f,0) with the slope capped at 1 / P_f,max, only up the line, only on the same line.
TEST(RisingTangent, IsTheTangentWithItsSlopeCappedAtFullPowerTime) {
  const double p_f_max = 1.2e6;  // 1 / P_f,max = 0.8333 s/MJ
  EXPECT_NEAR(*engine::rising_tangent_s(97.0, 0.5e-6, 90e6, 92e6, p_f_max), 98.0, 1e-12);
  EXPECT_NEAR(*engine::rising_tangent_s(97.0, 4.0e-6, 90e6, 92e6, p_f_max), 97.0 + 2.0 / 1.2,
              1e-12);
  EXPECT_NEAR(*engine::rising_tangent_s(97.0, -0.1e-6, 90e6, 92e6, p_f_max), 96.8, 1e-12);
  EXPECT_FALSE(engine::rising_tangent_s(97.0, 0.5e-6, 90e6, 88e6, p_f_max));  // down the line
  EXPECT_FALSE(engine::rising_tangent_s(97.0, 0.5e-6, 90e6, 92e6, 0.0));

  engine::WarmStart w;
  w.origin = {.valid = true,
              .fuel_j = 90e6,
              .battery_delta_j = -1e6,
              .mass_kg = 790.0,
              .battery_init_j = 2e6,
              .battery_path_bounds = false,
              .objective_s = 97.0,
              .dt_dfuel_s_per_j = 0.5e-6};
  LapProblem p = bahrain(92e6);
  p.battery_delta_j = -1e6;
  p.mass_kg = 790.0;
  p.battery_init_j = 3e6;  // not used without the path bounds
  EXPECT_NEAR(*engine::rising_tangent_s(w, p, p_f_max), 98.0, 1e-12);
  LapProblem other_mass = p;
  other_mass.mass_kg = 791.0;
  EXPECT_FALSE(engine::rising_tangent_s(w, other_mass, p_f_max));
  LapProblem other_charge = p;
  other_charge.battery_delta_j = 0.0;
  EXPECT_FALSE(engine::rising_tangent_s(w, other_charge, p_f_max));
  LapProblem bounded = p;
  bounded.variant.battery_path_bounds = true;
  EXPECT_FALSE(engine::rising_tangent_s(w, bounded, p_f_max));
  engine::WarmStart unsolved = w;
  unsolved.origin.valid = false;
  EXPECT_FALSE(engine::rising_tangent_s(unsolved, p, p_f_max));
}

// Up a line the lap lies above the tangent of the lap below it (convexity of T(ΔE_f) past the
// kink, which map builds' bounds rely on, api/rising_branch_stop.hpp). Where a lap prices fuel
// above 1 / P_f,max it says that it is one local minimum of several; nearer the kink it does not.
// Public car, 10 m: 86 -> 86.5 MJ warm (`lap_bench --step-m 10 --chain 86,86.5`), 85 MJ cold.
TEST(RisingBranch, LiesAboveTheTangentOfTheLapBelowAndSaysWhenItIsFarUp) {
  const LapSolution below = engine::solve_lap(bahrain(86e6));
  ASSERT_TRUE(below.converged()) << below.reason;
  ASSERT_TRUE(below.warm_start.origin.valid);
  EXPECT_EQ(below.warm_start.origin.fuel_j, 86e6);
  const double p_f_max = 100.0 / 3600.0 * lap_fixtures::kLhvJPerKg;  // (27)
  const double tangent = *engine::rising_tangent_s(below.warm_start, bahrain(86.5e6), p_f_max);
  const LapSolution up = engine::solve_lap(bahrain(86.5e6), {}, &below.warm_start);
  ASSERT_TRUE(up.converged()) << up.reason;
  EXPECT_GE(up.lap_time_s, tangent - 1e-3);
  EXPECT_GT(up.lap_time_s, below.lap_time_s);
  ASSERT_GT(up.sensitivities.dt_dfuel_s_per_j, 1.0 / p_f_max);
  ASSERT_FALSE(up.warnings.empty());
  EXPECT_NE(up.warnings.back().find("upper bound on the fastest"), std::string::npos)
      << up.warnings.back();

  const LapSolution near_kink = engine::solve_lap(bahrain(85e6));
  ASSERT_TRUE(near_kink.converged()) << near_kink.reason;
  EXPECT_GT(near_kink.sensitivities.dt_dfuel_s_per_j, 0.0);
  EXPECT_LT(near_kink.sensitivities.dt_dfuel_s_per_j, 1.0 / p_f_max);
  for (const auto& w : near_kink.warnings)
    EXPECT_EQ(w.find("local minima"), std::string::npos) << w;
}

}  // namespace
}  // namespace pitwall
