// engine/model/frontal_ldlt.hpp against a dense solve: solutions, inertia, singular matrices,
// on banded KKT-like matrices with a periodic wrap and dense rows, and on small dense ones that
// leave work to the final Bunch-Kaufman block.
#include "engine/model/frontal_ldlt.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

namespace pitwall {
namespace {

using engine::FrontalLdlt;

struct Triplets {
  int n = 0;
  std::vector<int> irn, jcn;
  std::vector<double> values;
  void add(int r, int c, double v) {  // 0-based in, 1-based stored, lower triangle
    if (r < c) std::swap(r, c);
    irn.push_back(r + 1);
    jcn.push_back(c + 1);
    values.push_back(v);
  }
  Eigen::MatrixXd dense() const {
    Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t e = 0; e < values.size(); ++e) {
      const int r = irn[e] - 1, c = jcn[e] - 1;
      k(r, c) += values[e];
      if (r != c) k(c, r) += values[e];
    }
    return k;
  }
};

// Per node: 3 "variables" (Hessian block coupled to the next node, indefinite in places, one
// of them with no diagonal at all) and 2 "constraint rows" with a zero diagonal coupling both
// nodes' variables; the last node wraps to the first; two dense rows touch every variable.
// With `segment_rows`, as many more dense rows, each touching the variables of its own stretch
// of nodes (a run of laps' per-lap limits). Rows are shuffled so that the order is the solver's
// job.
Triplets kkt_like(int nodes, unsigned seed, int segment_rows = 0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Triplets t;
  const int per = 5;
  t.n = nodes * per + 2 + segment_rows;
  std::vector<int> place(static_cast<std::size_t>(t.n));
  for (int i = 0; i < t.n; ++i) place[static_cast<std::size_t>(i)] = i;
  std::shuffle(place.begin(), place.end(), rng);
  auto id = [&](int node, int k) {
    return place[static_cast<std::size_t>((node % nodes) * per + k)];
  };
  for (int i = 0; i < nodes; ++i) {
    t.add(id(i, 0), id(i, 0), 2.0 + u(rng));
    t.add(id(i, 1), id(i, 1), i % 4 == 0 ? -1.0 + 0.2 * u(rng) : 1.0 + u(rng));
    t.add(id(i, 1), id(i, 0), 0.5 * u(rng));
    t.add(id(i, 2), id(i + 1, 0), 0.3 * u(rng));  // variable 2: no diagonal
    for (int r = 3; r < 5; ++r)
      for (int v : {0, 1, 2}) {
        t.add(id(i, r), id(i, v), u(rng));
        t.add(id(i, r), id(i + 1, v), 0.5 * u(rng));
      }
  }
  for (int d = 0; d < 2; ++d) {
    const int row = place[static_cast<std::size_t>(nodes * per + d)];
    for (int i = 0; i < nodes; ++i)
      for (int v : {0, 1, 2}) t.add(row, id(i, v), (d == 0 ? 1.0 : 0.5 * v) + 0.1 * u(rng));
    t.add(row, row, d == 0 ? 0.0 : -1e-3);
  }
  for (int g = 0; g < segment_rows; ++g) {
    const int row = place[static_cast<std::size_t>(nodes * per + 2 + g)];
    for (int i = g * nodes / segment_rows; i < (g + 1) * nodes / segment_rows; ++i)
      for (int v : {0, 1, 2}) t.add(row, id(i, v), u(rng));
  }
  return t;
}

int negative_eigenvalues(const Eigen::MatrixXd& k) {
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(k).eigenvalues();
  return static_cast<int>((ev.array() < 0.0).count());
}

void expect_solves(const Triplets& t, double pivot_tolerance, FrontalLdlt* out = nullptr) {
  FrontalLdlt f(t.n, t.irn.data(), t.jcn.data(), t.values.size());
  ASSERT_EQ(f.factorise(t.values.data(), pivot_tolerance), FrontalLdlt::Status::kOk);
  const Eigen::MatrixXd k = t.dense();
  EXPECT_EQ(f.negative_eigenvalues(), negative_eigenvalues(k));
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  Eigen::VectorXd b(t.n);
  for (int i = 0; i < t.n; ++i) b[i] = g(rng);
  const Eigen::VectorXd expected = k.fullPivLu().solve(b);
  std::vector<double> x(b.data(), b.data() + t.n);
  f.solve(x.data());
  for (int i = 0; i < t.n; ++i)
    EXPECT_NEAR(x[static_cast<std::size_t>(i)], expected[i], 1e-8 * (1.0 + std::abs(expected[i])))
        << "row " << i;
  if (out != nullptr) *out = f;
}

TEST(FrontalLdlt, SolvesBandedIndefiniteSystemsWithTheirInertia) {
  for (unsigned seed : {1u, 2u, 3u})
    for (double u : {1e-6, 1e-2, 0.1}) {
      SCOPED_TRACE(::testing::Message() << "seed " << seed << ", u " << u);
      const Triplets t = kkt_like(60, seed);
      FrontalLdlt f(t.n, t.irn.data(), t.jcn.data(), t.values.size());
      EXPECT_EQ(f.dense_rows(), 2);
      EXPECT_LE(f.bandwidth(), 40);  // the shuffle undone: a band, not the whole matrix
      expect_solves(t, u);
    }
}

// Dense rows of stretches of the band (a run of laps' per-lap limits) leave the front when
// their stretch is done: the front does not grow with their number, as it would if they all
// waited to the end.
TEST(FrontalLdlt, DenseRowsOfStretchesLeaveTheFrontWithTheirStretch) {
  // 50 nodes a stretch: 150 neighbours, dense (more than 64).
  const int nodes = 200, stretches = 4;
  const Triplets plain = kkt_like(nodes, 4);
  const Triplets with = kkt_like(nodes, 4, stretches);
  FrontalLdlt a(plain.n, plain.irn.data(), plain.jcn.data(), plain.values.size());
  FrontalLdlt b(with.n, with.irn.data(), with.jcn.data(), with.values.size());
  EXPECT_EQ(b.dense_rows(), 2 + stretches);
  ASSERT_EQ(a.factorise(plain.values.data(), 1e-6), FrontalLdlt::Status::kOk);
  FrontalLdlt solved = b;
  expect_solves(with, 1e-6, &solved);
  EXPECT_LE(solved.largest_front(), a.largest_front() + 2)
      << "plain " << a.largest_front() << ", with " << stretches << " stretch rows "
      << solved.largest_front();
}

TEST(FrontalLdlt, RefactorisesNewValuesOnTheSamePattern) {
  Triplets t = kkt_like(40, 5);
  FrontalLdlt f(t.n, t.irn.data(), t.jcn.data(), t.values.size());
  ASSERT_EQ(f.factorise(t.values.data(), 1e-6), FrontalLdlt::Status::kOk);
  for (double& v : t.values) v *= -1.5;  // negated: the inertia flips
  ASSERT_EQ(f.factorise(t.values.data(), 1e-6), FrontalLdlt::Status::kOk);
  EXPECT_EQ(f.negative_eigenvalues(), negative_eigenvalues(t.dense()));
}

// Pivots that fail both tests, even with every variable fully summed, are left to the final
// block, which LAPACK's Bunch-Kaufman factorises: with u = 1, a matrix of 1 on the diagonal and 2
// elsewhere has no acceptable pivot (1×1: 1 < 2; 2×2: growth (1·2 + 2·2)/3 > 1). With Ipopt's
// u ≤ 0.1 this is not seen on the lap NLP; these check the path and its inertia.
TEST(FrontalLdlt, LeavesUnacceptablePivotsToTheFinalBlock) {
  for (int n : {3, 5}) {
    Triplets t;
    t.n = n;
    for (int r = 0; r < n; ++r)
      for (int c = 0; c <= r; ++c) t.add(r, c, r == c ? 1.0 : 2.0);
    FrontalLdlt f(t.n, t.irn.data(), t.jcn.data(), t.values.size());
    expect_solves(t, 1.0, &f);
    EXPECT_EQ(f.final_block_size(), n);
  }
  // Random matrices over six orders of magnitude: whatever path they take, the same answers.
  for (unsigned seed = 1; seed <= 50; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0), exponent(-3.0, 3.0);
    Triplets t;
    t.n = 10;
    for (int r = 0; r < t.n; ++r)
      for (int c = 0; c <= r; ++c)
        if (r != c || r % 2 == 0) t.add(r, c, u(rng) * std::pow(10.0, exponent(rng)));
    expect_solves(t, seed % 2 == 0 ? 1.0 : 1e-6);
  }
}

TEST(FrontalLdlt, ReportsSingularMatrices) {
  Triplets t = kkt_like(20, 9);
  for (std::size_t e = 0; e < t.values.size(); ++e)  // a zero row and column
    if (t.irn[e] == 3 || t.jcn[e] == 3) t.values[e] = 0.0;
  FrontalLdlt f(t.n, t.irn.data(), t.jcn.data(), t.values.size());
  EXPECT_EQ(f.factorise(t.values.data(), 1e-6), FrontalLdlt::Status::kSingular);
  // and a structurally fine but rank-one 2×2 system, left to the final block
  Triplets r;
  r.n = 2;
  r.add(0, 0, 1.0);
  r.add(1, 0, 1.0);
  r.add(1, 1, 1.0);
  FrontalLdlt g(2, r.irn.data(), r.jcn.data(), r.values.size());
  EXPECT_EQ(g.factorise(r.values.data(), 1e-6), FrontalLdlt::Status::kSingular);
}

}  // namespace
}  // namespace pitwall
