// MUMPS behind Ipopt's MA27 hook (engine/model/cached_mumps.hpp): the same solves as Ipopt's own
// MUMPS interface, with each sparsity pattern ordered and analysed once per process.
#include "engine/model/cached_mumps.hpp"

#include <gtest/gtest.h>

#include "engine/lap/lap_solver.hpp"
#include "tests/engine/lap/lap_fixtures.hpp"

namespace pitwall {
namespace {

using engine::LapOptions;
using engine::LapProblem;
using engine::LapSolution;

LapProblem bahrain(double step_m, double fuel_j) {
  LapProblem p = lap_fixtures::nominal_problem(lap_fixtures::sakhir_track(step_m));
  p.fuel_j = fuel_j;
  return p;
}

// Ipopt's own MUMPS interface, or ours with the analysis kept (and the slack rows and the
// frontal factorisation as asked).
LapOptions with_reuse(bool reuse, bool eliminate_slacks = false, bool frontal = false) {
  LapOptions o;
  o.reuse_mumps_analysis = reuse;
  o.eliminate_slack_rows = eliminate_slacks;
  o.frontal_factorisation = frontal;
  return o;
}

void expect_same_laps(const LapSolution& reference, const LapSolution& other) {
  ASSERT_TRUE(reference.converged()) << reference.reason;
  ASSERT_TRUE(other.converged()) << other.reason;
  EXPECT_EQ(other.diagnostics.brake_phases, reference.diagnostics.brake_phases);
  EXPECT_NEAR(other.diagnostics.iterations, reference.diagnostics.iterations, 2);
  EXPECT_NEAR(other.lap_time_s, reference.lap_time_s, 1e-6);
  for (std::size_t i = 0; i < reference.trajectory.v_mps.size(); ++i)
    EXPECT_NEAR(other.trajectory.v_mps[i], reference.trajectory.v_mps[i], 1e-4) << "node " << i;
}

void expect_same_solve(const LapSolution& a, const LapSolution& b) {
  ASSERT_TRUE(a.converged()) << a.reason;
  ASSERT_TRUE(b.converged()) << b.reason;
  // Same ordering, pivoting and inertia, so the same Ipopt path: any difference in the
  // factorisation or the inertia it reports would change the iterations or the point.
  EXPECT_EQ(a.diagnostics.iterations, b.diagnostics.iterations);
  EXPECT_EQ(a.diagnostics.brake_phases, b.diagnostics.brake_phases);
  EXPECT_NEAR(a.lap_time_s, b.lap_time_s, 1e-9);
  ASSERT_EQ(a.trajectory.v_mps.size(), b.trajectory.v_mps.size());
  for (std::size_t i = 0; i < a.trajectory.v_mps.size(); ++i)
    EXPECT_NEAR(a.trajectory.v_mps[i], b.trajectory.v_mps[i], 1e-8) << "node " << i;
}

// Fuel-limited (one brake phase), cold and warm-started, and past the kink of Fig. 8 (two
// phases, the second with Hessian regularisation and its extra factorisations).
TEST(CachedMumps, SolvesLikeIpoptsOwnMumpsInterface) {
  const LapProblem p = bahrain(10.0, 65e6);
  const LapSolution own = engine::solve_lap(p, with_reuse(false));
  const LapSolution cached = engine::solve_lap(p, with_reuse(true));
  expect_same_solve(own, cached);
  LapProblem next = p;
  next.fuel_j += 1e6;
  expect_same_solve(engine::solve_lap(next, with_reuse(false), &own.warm_start),
                    engine::solve_lap(next, with_reuse(true), &cached.warm_start));

  const LapProblem rising = bahrain(10.0, 84e6);
  const LapSolution own_rising = engine::solve_lap(rising, with_reuse(false));
  const LapSolution cached_rising = engine::solve_lap(rising, with_reuse(true));
  EXPECT_EQ(cached_rising.diagnostics.brake_phases, 2);
  expect_same_solve(own_rising, cached_rising);
}

// The slack rows eliminated (engine/model/slack_elimination.hpp): the same system solved by
// other pivots, so the same Ipopt path up to rounding, on both branches of Fig. 8; and no
// factorisation of these laps needs the full system.
TEST(CachedMumps, EliminatingTheSlackRowsSolvesTheSameLaps) {
  for (const double fuel_j : {65e6, 84e6}) {
    const LapProblem p = bahrain(10.0, fuel_j);
    const LapSolution full = engine::solve_lap(p, with_reuse(true, false));
    const auto before = engine::cached_mumps::counters();
    const LapSolution reduced = engine::solve_lap(p, with_reuse(true, true));
    const auto after = engine::cached_mumps::counters();
    SCOPED_TRACE(::testing::Message() << "fuel " << fuel_j << " J");
    expect_same_laps(full, reduced);
    EXPECT_GT(after.factorizations, before.factorizations);
    EXPECT_EQ(after.reduced_factorizations - before.reduced_factorizations,
              after.factorizations - before.factorizations);
  }
}

// The frontal LDLᵀ (engine/model/frontal_ldlt.hpp) instead of MUMPS on the reduced system: other
// pivots, the same inertia, so the same path up to rounding; every factorisation is its own
// (none falls back to MUMPS), cold and warm-started, on both branches of Fig. 8.
TEST(CachedMumps, TheFrontalFactorisationSolvesTheSameLaps) {
  for (const double fuel_j : {65e6, 84e6}) {
    SCOPED_TRACE(::testing::Message() << "fuel " << fuel_j << " J");
    const LapProblem p = bahrain(10.0, fuel_j);
    const LapSolution mumps = engine::solve_lap(p, with_reuse(true, true, false));
    const auto before = engine::cached_mumps::counters();
    const LapSolution frontal = engine::solve_lap(p, with_reuse(true, true, true));
    LapProblem next = p;
    next.fuel_j += 1e6;
    const LapSolution frontal_warm =
        engine::solve_lap(next, with_reuse(true, true, true), &frontal.warm_start);
    const auto after = engine::cached_mumps::counters();
    expect_same_laps(mumps, frontal);
    expect_same_laps(engine::solve_lap(next, with_reuse(true, true, false), &mumps.warm_start),
                     frontal_warm);
    EXPECT_GT(after.factorizations, before.factorizations);
    EXPECT_EQ(after.frontal_factorizations - before.frontal_factorizations,
              after.factorizations - before.factorizations);
  }
}

TEST(CachedMumps, AnalysesEachSparsityPatternOncePerProcess) {
  engine::cached_mumps::clear();
  const auto before = engine::cached_mumps::counters();
  const LapSolution first = engine::solve_lap(bahrain(10.0, 65e6));
  ASSERT_TRUE(first.converged()) << first.reason;
  ASSERT_EQ(first.diagnostics.brake_phases, 1);
  const auto after_first = engine::cached_mumps::counters();
  EXPECT_EQ(after_first.analyses - before.analyses, 1);

  // Another allocation on the same layout: the analysis is reused, not redone.
  LapProblem other = bahrain(10.0, 66e6);
  const LapSolution second = engine::solve_lap(other, {}, &first.warm_start);
  ASSERT_TRUE(second.converged()) << second.reason;
  const auto after_second = engine::cached_mumps::counters();
  EXPECT_EQ(after_second.analyses, after_first.analyses);
  EXPECT_EQ(after_second.reused_analyses - after_first.reused_analyses, 1);
  EXPECT_GT(after_second.factorizations, after_first.factorizations);
  EXPECT_GE(after_second.solves - after_first.solves,
            after_second.factorizations - after_first.factorizations);

  // A different discretisation is a different pattern: analysed, and solved correctly.
  const LapSolution coarse = engine::solve_lap(bahrain(20.0, 65e6));
  ASSERT_TRUE(coarse.converged()) << coarse.reason;
  EXPECT_EQ(engine::cached_mumps::counters().analyses, after_second.analyses + 1);
  expect_same_solve(coarse, engine::solve_lap(bahrain(20.0, 65e6), with_reuse(false)));
}

}  // namespace
}  // namespace pitwall
