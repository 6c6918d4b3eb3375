#pragma once
// A lap sensitivity against a central finite difference: two solves of the problem moved by +-h,
// warm-started from the base lap, and the relative error, printed so that a test's per-quantity
// tolerances show how close each quantity is to its bound.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/lap/lap_problem.hpp"
#include "engine/lap/lap_solution.hpp"
#include "engine/lap/lap_solver.hpp"

namespace pitwall::lap_fixtures {

// (T(base + h) - T(base - h)) / 2h, with `change(problem, delta)` moving the problem by delta.
template <typename Change>
double finite_difference(const engine::LapProblem& base, const engine::WarmStart& warm, double h,
                         Change change) {
  engine::LapProblem plus = base, minus = base;
  change(plus, h);
  change(minus, -h);
  const engine::LapSolution a = engine::solve_lap(plus, {}, &warm);
  const engine::LapSolution b = engine::solve_lap(minus, {}, &warm);
  EXPECT_TRUE(a.converged()) << a.reason;
  EXPECT_TRUE(b.converged()) << b.reason;
  return (a.lap_time_s - b.lap_time_s) / (2.0 * h);
}

// |multiplier - finite difference| / |finite difference|.
inline double relative_error(const char* quantity, double multiplier, double fd) {
  const double e = std::abs(multiplier - fd) / std::abs(fd);
  std::printf("[ sensitivity ] %s: multiplier %.6e, finite difference %.6e, error %.4f %%\n",
              quantity, multiplier, fd, 100.0 * e);
  return e;
}

}  // namespace pitwall::lap_fixtures
