// engine/model/slack_elimination.hpp on augmented systems laid out as Ipopt's: the solution and
// the inertia of the reduced system are those of the full one, for both pivots.
#include "engine/model/slack_elimination.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

namespace pitwall {
namespace {

using engine::SlackElimination;

// Lower-triangle triplets (1-based) of
//   [ W + Σx   0    Jcᵀ   Jdᵀ ]
//   [   0      Σs   0     −I  ]
//   [  Jc      0    0     0   ]
//   [  Jd     −I    0    −δd I]
// with every inequality row sparse except the last, which touches every variable.
struct Augmented {
  int nx = 0, nc = 0, nd = 0;
  std::vector<int> irn, jcn;
  std::vector<double> values;
  int n() const { return nx + 2 * nd + nc; }
  int s(int i) const { return nx + i; }
  int yc(int i) const { return nx + nd + i; }
  int yd(int i) const { return nx + nd + nc + i; }
  void add(int r, int c, double v) {
    if (r < c) std::swap(r, c);
    irn.push_back(r + 1);
    jcn.push_back(c + 1);
    values.push_back(v);
  }
  Eigen::MatrixXd dense() const {
    Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n(), n());
    for (std::size_t e = 0; e < values.size(); ++e) {
      const int r = irn[e] - 1, c = jcn[e] - 1;
      k(r, c) += values[e];
      if (r != c) k(c, r) += values[e];
    }
    return k;
  }
};

Augmented make_system(const std::vector<double>& slack_pivots, double delta_d) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Augmented a;
  a.nx = 70;
  a.nc = 3;
  a.nd = static_cast<int>(slack_pivots.size()) + 1;
  // W: tridiagonal, indefinite in places.
  for (int i = 0; i < a.nx; ++i) {
    a.add(i, i, i % 7 == 3 ? -0.5 + 0.1 * u(rng) : 2.0 + u(rng));
    if (i > 0) a.add(i, i - 1, 0.3 * u(rng));
  }
  for (int j = 0; j < a.nc; ++j)
    for (int i = 5 * j; i < 5 * j + 3; ++i) a.add(a.yc(j), i, u(rng));
  for (int j = 0; j < a.nd; ++j) {
    a.add(a.s(j), a.s(j), j + 1 < a.nd ? slack_pivots[static_cast<std::size_t>(j)] : 1e-3);
    a.add(a.yd(j), a.s(j), -1.0);
    a.add(a.yd(j), a.yd(j), -delta_d);
    if (j + 1 == a.nd) {  // dense: keeps its slack
      for (int i = 0; i < a.nx; ++i) a.add(a.yd(j), i, u(rng));
      continue;
    }
    // Three variables, the outer two not coupled in W: J_tᵀJ_t needs an entry W lacks.
    const int first = (7 * j) % (a.nx - 4);
    for (int i : {first, first + 1, first + 3}) a.add(a.yd(j), i, u(rng));
  }
  a.add(a.yd(0), 0, 0.25);  // a duplicate triplet: summed
  return a;
}

Eigen::MatrixXd reduced_dense(const SlackElimination& e, const std::vector<double>& values) {
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(e.reduced_n(), e.reduced_n());
  for (std::size_t t = 0; t < values.size(); ++t) {
    const int r = e.reduced_irn()[t] - 1, c = e.reduced_jcn()[t] - 1;
    k(r, c) += values[t];
    if (r != c) k(c, r) += values[t];
  }
  return k;
}

int negative_eigenvalues(const Eigen::MatrixXd& k) {
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(k).eigenvalues();
  return static_cast<int>((ev.array() < 0.0).count());
}

void expect_same_solution_and_inertia(const Augmented& a, int expected_two_by_two) {
  SlackElimination e(a.n(), a.irn.data(), a.jcn.data(), a.values.size());
  ASSERT_EQ(e.eliminated(), a.nd - 1);  // every slack but the dense row's
  ASSERT_EQ(e.reduced_n(), a.n() - e.eliminated());
  std::vector<double> reduced;
  ASSERT_TRUE(e.reduce(a.values.data(), reduced));
  EXPECT_EQ(e.two_by_two_pivots(), expected_two_by_two);

  const Eigen::MatrixXd full = a.dense();
  const Eigen::MatrixXd small = reduced_dense(e, reduced);
  const int negative = negative_eigenvalues(full);
  EXPECT_GE(negative, a.nc + a.nd);  // W is indefinite: more than the constraint rows' count
  EXPECT_EQ(negative_eigenvalues(small), negative);

  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  Eigen::VectorXd rhs(a.n());
  for (int i = 0; i < a.n(); ++i) rhs[i] = g(rng);
  const Eigen::VectorXd expected = full.fullPivLu().solve(rhs);

  std::vector<double> x(rhs.data(), rhs.data() + a.n());
  Eigen::VectorXd r(e.reduced_n());
  e.reduce_rhs(x.data(), r.data());
  const Eigen::VectorXd y = small.fullPivLu().solve(r);
  e.recover(y.data(), x.data());
  for (int i = 0; i < a.n(); ++i)
    EXPECT_NEAR(x[static_cast<std::size_t>(i)], expected[i], 1e-8 * (1.0 + std::abs(expected[i])))
        << "row " << i;
}

// Σs from an active inequality (large) to an inactive one (tiny): the first take the 1×1 pivot,
// the ones below |b| = 1 the 2×2.
TEST(SlackElimination, SolvesTheFullSystemWithEitherPivot) {
  const std::vector<double> pivots = {1e8, 30.0, 1.0, 2.5, 0.5, 1e-3, 1e-9, 1e-15, 4.0, 1e-6};
  expect_same_solution_and_inertia(make_system(pivots, 0.0), 5);
  expect_same_solution_and_inertia(make_system(pivots, 1e-8), 5);  // Ipopt's δd > 0
}

// d = 0: a variable with one row, no bound and no curvature (the race NLP's T_nom of a
// one-piece map before Ipopt perturbs it) has a slack's pattern; the 2×2 pivot [0 b; b c] is
// indefinite (det = −b²) and takes it.
TEST(SlackElimination, AZeroPivotRowTakesTheTwoByTwoPivot) {
  const std::vector<double> pivots = {1e8, 0.0, 1.0, 0.0, 1e-3};
  expect_same_solution_and_inertia(make_system(pivots, 0.0), 3);
  expect_same_solution_and_inertia(make_system(pivots, 1e-8), 3);
}

TEST(SlackElimination, RefusesValuesWithoutAValidPivot) {
  Augmented a = make_system({1.0, 2.0, 1e-4}, 0.0);
  SlackElimination e(a.n(), a.irn.data(), a.jcn.data(), a.values.size());
  std::vector<double> reduced;
  ASSERT_TRUE(e.reduce(a.values.data(), reduced));
  for (std::size_t t = 0; t < a.values.size(); ++t)
    if (a.irn[t] == a.s(1) + 1 && a.jcn[t] == a.s(1) + 1) a.values[t] = -1.0;  // Σs < 0
  EXPECT_FALSE(e.reduce(a.values.data(), reduced));

  // d = 0 and b = 0: a zero row, singular whatever the pivot.
  a = make_system({1.0, 0.0, 1e-4}, 0.0);
  for (std::size_t t = 0; t < a.values.size(); ++t)
    if (a.irn[t] == a.yd(1) + 1 && a.jcn[t] == a.s(1) + 1) a.values[t] = 0.0;
  SlackElimination zero(a.n(), a.irn.data(), a.jcn.data(), a.values.size());
  EXPECT_FALSE(zero.reduce(a.values.data(), reduced));
}

TEST(SlackElimination, LeavesMatricesWithoutSlackRowsAlone) {
  // A tridiagonal matrix: every row has two neighbours but the ends, which are each other's
  // neighbour's neighbours; a 2×2 matrix is an isolated pair.
  const std::vector<int> irn = {1, 2, 2};
  const std::vector<int> jcn = {1, 1, 2};
  SlackElimination e(2, irn.data(), jcn.data(), irn.size());
  EXPECT_EQ(e.eliminated(), 0);
  EXPECT_EQ(e.reduced_n(), 2);
}

}  // namespace
}  // namespace pitwall
