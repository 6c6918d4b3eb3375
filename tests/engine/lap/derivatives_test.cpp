// Exact derivatives of the lap NLP against central finite differences, block by block, at
// random points; the mass sensitivity of the Lagrangian; and Ipopt's own second-order
// derivative checker on a small track.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "engine/lap/lap_nlp.hpp"
#include "engine/lap/lap_setup.hpp"
#include "engine/lap/lap_solver.hpp"
#include "tests/engine/lap/lap_fixtures.hpp"

namespace pitwall {
namespace {

using engine::LapProblem;
using engine::RowExtent;
using engine::lap::Family;
using engine::lap::LapNlp;
using engine::lap::NlpSetup;

// A small problem: a 300 m oval sampled at 10 m with every row type present. With battery
// states the MGU-K limit is measured at the DC side (the 2026 rules' way), so the deploy and
// harvest shaft limits differ and the NLP keeps two MGU-K power rows; without, they are equal
// and it merges them into one. Without the MGU-H, (29) is 0 (the battery piece's written-out
// derivatives take its coefficients from the model function, lap_pieces.hpp).
// With battery states the rules also have a deploy taper (the 2026 rules' kind), its corners
// placed among the random points' speeds (about 25-60 m/s) so that its smooth hinges are curved
// there, a full-throttle harvest limit below the harvest limit (C5.12.4) and active aero, with
// Straight Mode on part of each straight (so that some nodes join intervals of both modes).
LapProblem small_problem(bool battery_states, bool mgu_h = true) {
  LapProblem p = lap_fixtures::nominal_problem(lap_fixtures::oval_track(60.0, 25.0, 10.0));
  p.fuel_j = 2.5e6;
  p.car.has_mgu_h = mgu_h;
  p.variant.battery_path_bounds = battery_states;
  if (battery_states) {
    p.rules.mgu_k_limit_point = engine::PowerMeasurePoint::kDc;
    p.rules.mgu_k_deploy_taper = {{30.0, 120e3}, {40.0, 60e3}, {45.0, 0.0}};
    p.rules.mgu_k_full_throttle_harvest_max_w = 60e3;
    p.rules.active_aero = true;
    p.car.has_straight_mode = true;
    p.car.straight_mode = {0.6, 0.7};
    p.track.straight_mode_zones = {{5.0, 55.0}, {145.0, 185.0}};
  }
  return p;
}

NlpSetup make_setup(const LapProblem& p);

TEST(LapLayout, MergesTheMguKPowerRowsOnlyForEqualLimits) {
  for (bool states : {false, true}) {
    const LapProblem p = small_problem(states);
    const auto limits = engine::lap::power_limits(p.car, p.rules);
    const auto l = make_setup(p).layout;
    EXPECT_EQ(l.has(Family::kMguKPower), !states);
    EXPECT_EQ(l.has(Family::kDeployPower), states);
    EXPECT_EQ(l.has(Family::kHarvestPower), states);
    EXPECT_EQ(limits.deploy_max_w == limits.harvest_max_w, !states);
    EXPECT_EQ(l.has(Family::kFullThrottleHarvest), states);
  }
}

// Half the intervals braking (so the (55) row is live), half not.
std::vector<signed char> mixed_regime(std::size_t n) {
  std::vector<signed char> r(n);
  for (std::size_t i = 0; i < n; ++i)
    r[i] = i % 2 ? engine::lap::kRegimeBraking : engine::lap::kRegimeFree;
  return r;
}

NlpSetup make_setup(const LapProblem& p) {
  const engine::Car car = p.car;
  const auto limits = engine::lap::power_limits(car, p.rules);
  const auto data = engine::lap::build_problem_data(p, car, limits);
  engine::LapOptions options;
  options.relaxation.control_regularization_s = 1e-4;  // exercise the term
  return engine::lap::build_setup(p, car, limits, data, options, mixed_regime(p.track.size()));
}

struct Sizes {
  int n = 0, m = 0, nnz_jac = 0, nnz_h = 0;
};

Sizes sizes(const LapNlp& nlp) {
  const engine::NlpSizes z = nlp.sizes();
  return {z.n, z.m, z.jacobian_nonzeros, z.hessian_nonzeros};
}

// A random point around the guess: squared speeds within +-20 %, controls random in a box, so
// that all terms are active and no grip function sits on its F_p = 0 seam.
std::vector<double> random_point(const NlpSetup& setup, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.8, 1.2), c(0.05, 1.5);
  std::vector<double> x = setup.x0;
  const auto& l = setup.layout;
  for (int i = 0; i < l.nodes; ++i) {
    x[l.var(i, engine::lap::kSlotY)] *= u(rng);
    x[l.var(i, engine::lap::kSlotFa)] = c(rng);
    x[l.var(i, engine::lap::kSlotFw)] = c(rng);
    x[l.var(i, engine::lap::kSlotFkp)] = 0.3 * c(rng);
    x[l.var(i, engine::lap::kSlotFkm)] = -0.3 * c(rng);
    x[l.var(i, engine::lap::kSlotFb)] = c(rng);
    if (l.battery_states) x[l.var(i, engine::lap::kSlotEb)] = 2.0 + 0.5 * c(rng);
  }
  return x;
}

std::vector<double> dense_jacobian(LapNlp& nlp, const Sizes& s, const std::vector<double>& x) {
  std::vector<int> rows(s.nnz_jac), cols(s.nnz_jac);
  std::vector<double> vals(s.nnz_jac);
  nlp.jacobian_structure(rows.data(), cols.data());
  nlp.jacobian_values(x.data(), true, vals.data());
  std::vector<double> dense(static_cast<std::size_t>(s.m) * s.n, 0.0);
  for (int k = 0; k < s.nnz_jac; ++k) dense[rows[k] * s.n + cols[k]] += vals[k];
  return dense;
}

// sigma grad f + J^T lambda.
std::vector<double> lagrangian_gradient(LapNlp& nlp, const Sizes& s, const std::vector<double>& x,
                                        double sigma, const std::vector<double>& lambda) {
  std::vector<double> grad(s.n);
  nlp.objective_gradient(x.data(), true, grad.data());
  for (double& g : grad) g *= sigma;
  const auto jac = dense_jacobian(nlp, s, x);
  for (int r = 0; r < s.m; ++r)
    for (int k = 0; k < s.n; ++k) grad[k] += lambda[r] * jac[r * s.n + k];
  return grad;
}

std::vector<double> dense_hessian(LapNlp& nlp, const Sizes& s, const std::vector<double>& x,
                                  double sigma, const std::vector<double>& lambda) {
  std::vector<int> rows(s.nnz_h), cols(s.nnz_h);
  std::vector<double> vals(s.nnz_h);
  nlp.hessian_structure(rows.data(), cols.data());
  nlp.hessian_values(x.data(), true, sigma, lambda.data(), vals.data());
  std::vector<double> dense(static_cast<std::size_t>(s.n) * s.n, 0.0);
  for (int k = 0; k < s.nnz_h; ++k) {
    EXPECT_GE(rows[k], cols[k]) << "Hessian entries must be in the lower triangle";
    dense[rows[k] * s.n + cols[k]] += vals[k];
    if (rows[k] != cols[k]) dense[cols[k] * s.n + rows[k]] += vals[k];
  }
  return dense;
}

double scale_of(double a, double b) {
  return std::max({1.0, std::abs(a), std::abs(b)});
}

// Parameters: battery states (true) or the lap battery row; with the MGU-H (true) or without.
class DerivativesTest : public ::testing::TestWithParam<std::tuple<bool, bool>> {
 protected:
  static LapProblem problem() {
    return small_problem(std::get<0>(GetParam()), std::get<1>(GetParam()));
  }
};

TEST_P(DerivativesTest, JacobianMatchesFiniteDifferences) {
  const NlpSetup setup = make_setup(problem());
  LapNlp nlp(setup);
  const Sizes s = sizes(nlp);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    std::vector<double> x = random_point(setup, rng);
    const auto jac = dense_jacobian(nlp, s, x);
    std::vector<double> gp(s.m), gm(s.m);
    double worst = 0.0;
    for (int k = 0; k < s.n; ++k) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[k]));
      const double xk = x[k];
      x[k] = xk + h;
      nlp.constraints(x.data(), true, gp.data());
      x[k] = xk - h;
      nlp.constraints(x.data(), true, gm.data());
      x[k] = xk;
      for (int r = 0; r < s.m; ++r) {
        const double fd = (gp[r] - gm[r]) / (2.0 * h);
        const double exact = jac[r * s.n + k];
        const double err = std::abs(fd - exact) / scale_of(fd, exact);
        worst = std::max(worst, err);
        int interval = 0;
        const Family f = setup.layout.family_of_row(r, &interval);
        ASSERT_LT(err, 1e-6) << "row " << r << " (" << engine::lap::descriptor(f).name
                             << ", interval " << interval << ") column " << k << ": exact " << exact
                             << " fd " << fd;
      }
    }
    EXPECT_LT(worst, 1e-6);
  }
}

TEST_P(DerivativesTest, ObjectiveGradientMatchesFiniteDifferences) {
  const NlpSetup setup = make_setup(problem());
  LapNlp nlp(setup);
  const Sizes s = sizes(nlp);
  std::mt19937 rng(11);
  std::vector<double> x = random_point(setup, rng);
  std::vector<double> grad(s.n);
  nlp.objective_gradient(x.data(), true, grad.data());
  for (int k = 0; k < s.n; ++k) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[k]));
    const double xk = x[k];
    double fp = 0.0, fm = 0.0;
    x[k] = xk + h;
    nlp.objective(x.data(), true, fp);
    x[k] = xk - h;
    nlp.objective(x.data(), true, fm);
    x[k] = xk;
    const double fd = (fp - fm) / (2.0 * h);
    EXPECT_LT(std::abs(fd - grad[k]) / scale_of(fd, grad[k]), 1e-7) << "column " << k;
  }
}

// Each block of the Lagrangian's Hessian on its own: the objective (sigma = 1) and each kind of
// row (multipliers random on that kind only), against differences of the exact gradient.
TEST_P(DerivativesTest, HessianBlocksMatchFiniteDifferences) {
  const NlpSetup setup = make_setup(problem());
  LapNlp nlp(setup);
  const Sizes s = sizes(nlp);
  const auto& l = setup.layout;
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> lam(-1.0, 1.0);
  std::vector<double> x = random_point(setup, rng);
  // Blocks: -1 = objective, then each family the layout has (its rows' multipliers random).
  std::vector<int> blocks = {-1};
  for (int f = 0; f < engine::lap::kFamilyCount; ++f)
    if (l.has(static_cast<Family>(f))) blocks.push_back(f);
  for (int block : blocks) {
    std::vector<double> lambda(s.m, 0.0);
    double sigma = 0.0;
    if (block == -1) {
      sigma = 1.0;
    } else {
      const Family f = static_cast<Family>(block);
      const int count = engine::lap::descriptor(f).extent == RowExtent::kPerProblem ? 1 : l.nodes;
      for (int i = 0; i < count; ++i) lambda[l.row(f, i)] = lam(rng);
    }
    const auto hess = dense_hessian(nlp, s, x, sigma, lambda);
    for (int k = 0; k < s.n; ++k) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[k]));
      const double xk = x[k];
      x[k] = xk + h;
      const auto gp = lagrangian_gradient(nlp, s, x, sigma, lambda);
      x[k] = xk - h;
      const auto gm = lagrangian_gradient(nlp, s, x, sigma, lambda);
      x[k] = xk;
      for (int j = 0; j < s.n; ++j) {
        const double fd = (gp[j] - gm[j]) / (2.0 * h);
        const double exact = hess[j * s.n + k];
        ASSERT_LT(std::abs(fd - exact) / scale_of(fd, exact), 1e-5)
            << "block " << block << " entry (" << j << ", " << k << "): exact " << exact << " fd "
            << fd;
      }
    }
  }
}

// dT/dm comes from d/dm of the Lagrangian at fixed x and multipliers.
TEST_P(DerivativesTest, MassDerivativeMatchesFiniteDifferences) {
  LapProblem p = problem();
  const NlpSetup setup = make_setup(p);
  LapNlp nlp(setup);
  const Sizes s = sizes(nlp);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> lam(-1.0, 1.0);
  const std::vector<double> x = random_point(setup, rng);
  std::vector<double> lambda(s.m);
  for (double& v : lambda) v = lam(rng);
  auto lagrangian = [&](double mass) {
    NlpSetup other = setup;
    other.mass_kg = mass;
    LapNlp n2(other);
    double f = 0.0;
    std::vector<double> g(s.m);
    n2.objective(x.data(), true, f);
    n2.constraints(x.data(), true, g.data());
    double total = 0.5 * f;
    for (int r = 0; r < s.m; ++r) total += lambda[r] * g[r];
    return total;
  };
  const double h = 1e-3;
  const double fd = (lagrangian(p.mass_kg + h) - lagrangian(p.mass_kg - h)) / (2.0 * h);
  const double exact = nlp.mass_derivative(x.data(), lambda.data(), 0.5);
  EXPECT_NEAR(exact, fd, 1e-6 * scale_of(exact, fd));
}

INSTANTIATE_TEST_SUITE_P(BatterySumOrStates, DerivativesTest,
                         ::testing::Combine(::testing::Bool(), ::testing::Bool()));

// Ipopt's own checker (derivative_test = second-order) at the starting point of a small lap
// (12 nodes: the checker's cost grows with the number of variables times rows).
// The convexified Hessian of the runs with fixed regimes (docs/lap-solver.md, "Rising branch"):
// each lap energy row's contribution lambda * Hessian is replaced by its PSD part, i.e. it is
// PSD, the exact contribution has negative curvature it removes (H_conv - H_exact is PSD and not
// 0), and once the barrier parameter reaches exact_hessian_mu the Hessian is exact again.
TEST(ConvexifiedHessian, EnergyRowsEnterByTheirPositiveSemidefinitePart) {
  const LapProblem p = small_problem(false);
  NlpSetup exact_setup = make_setup(p);
  NlpSetup convex_setup = exact_setup;
  convex_setup.convex_energy_hessian = true;
  convex_setup.exact_hessian_mu = 1e-6;
  LapNlp exact(exact_setup), convex(convex_setup);
  const Sizes s = sizes(exact);
  std::mt19937 rng(7);
  const std::vector<double> x = random_point(exact_setup, rng);
  const auto& l = exact.layout();
  auto min_eigenvalue = [&](const std::vector<double>& dense) {
    const Eigen::Map<const Eigen::MatrixXd> a(dense.data(), s.n, s.n);
    return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(a).eigenvalues().minCoeff();
  };
  for (Family f : {Family::kFuel, Family::kDeploy, Family::kHarvest, Family::kBattery}) {
    const int row = l.row(f);
    if (row < 0) continue;
    for (double sign : {1.0, -1.0}) {
      std::vector<double> lambda(s.m, 0.0);
      lambda[row] = sign;
      const auto h_exact = dense_hessian(exact, s, x, 0.0, lambda);
      const auto h_convex = dense_hessian(convex, s, x, 0.0, lambda);
      std::vector<double> diff(h_convex.size());
      for (std::size_t k = 0; k < diff.size(); ++k) diff[k] = h_convex[k] - h_exact[k];
      EXPECT_GE(min_eigenvalue(h_convex), -1e-10) << "row " << row << " sign " << sign;
      EXPECT_GE(min_eigenvalue(diff), -1e-10) << "row " << row << " sign " << sign;
      if (f == Family::kFuel) {  // linear: no curvature to remove
        EXPECT_NEAR(min_eigenvalue(h_exact), 0.0, 1e-12);
      } else {
        EXPECT_LT(min_eigenvalue(h_exact), -1e-8) << "row " << row << " sign " << sign;
      }
    }
  }
  // At the last barrier problem the exact Hessian is back.
  std::vector<double> lambda(s.m, 0.5);
  convex.on_iteration(10, 1e-7, 0.0, 0.0);
  EXPECT_FALSE(convex.convexifying());
  const auto a = dense_hessian(exact, s, x, 1.0, lambda);
  const auto b = dense_hessian(convex, s, x, 1.0, lambda);
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k], b[k]) << "entry " << k;
}

TEST(IpoptDerivativeChecker, FindsNoErrorsOnASmallTrack) {
  for (bool states : {false, true}) {
    LapProblem p = lap_fixtures::nominal_problem(lap_fixtures::oval_track(20.0, 12.0, 10.0));
    p.fuel_j = 1.0e6;
    p.variant.battery_path_bounds = states;
    engine::LapOptions o;
    o.derivative_check = true;
    o.max_iterations = 1;
    const auto sol = engine::solve_lap(p, o);
    EXPECT_EQ(sol.diagnostics.derivative_check_errors, 0)
        << sol.diagnostics.derivative_check_output;
  }
}

}  // namespace
}  // namespace pitwall
