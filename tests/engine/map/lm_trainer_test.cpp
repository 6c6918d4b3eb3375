// The Levenberg-Marquardt trainer: recovers known smooth functions to the noise level, keeps
// one-sided (hinge) samples on their side, and is deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/map/lm_trainer.hpp"
#include "engine/map/rng.hpp"

namespace pitwall::engine {
namespace {

struct Data {
  TrainingSamples train{2}, validation{2}, clean{2};
};

// f(x, y) = sin(x) + 0.5 y^2 on [-2, 2] x [-1, 1], plus noise.
Data smooth_data(double noise, std::uint64_t seed) {
  Data d;
  FitRng rng(seed);
  for (int i = 0; i < 600; ++i) {
    const double x[2] = {rng.uniform(-2, 2), rng.uniform(-1, 1)};
    const double f = std::sin(x[0]) + 0.5 * x[1] * x[1];
    const double y = f + noise * (rng.uniform01() + rng.uniform01() + rng.uniform01() - 1.5) * 2.0;
    (i % 4 == 0 ? d.validation : d.train).add(x, y, 1.0, SampleKind::kEquality);
    d.clean.add(x, f, 1.0, SampleKind::kEquality);
  }
  return d;
}

TanhNetwork shaped(Eigen::Index hidden) {
  TanhNetwork net = make_tanh_network(2, hidden);
  set_scalings(net, Eigen::Vector2d(-2, -1), Eigen::Vector2d(2, 1), -1.0, 1.5);
  return net;
}

TEST(LmTrainer, RecoversSmoothFunctionToNoiseLevel) {
  const double noise = 0.01;  // the uniform sum above has standard deviation noise
  const Data d = smooth_data(noise, 3);
  TanhNetwork net = shaped(10);
  LmOptions o;
  const LmReport r = train_network(net, d.train, d.validation, o);
  EXPECT_LT(r.validation_rmse, 1.3 * noise) << r.stop_reason;
  EXPECT_LT(samples_rmse(net, d.clean), 0.5 * noise);  // the fit is closer to f than the data
  EXPECT_GE(r.restart_used, 0);
  EXPECT_EQ(r.restart_validation_rmse.size(), 3u);
}

TEST(LmTrainer, DeterministicAcrossRuns) {
  const Data d = smooth_data(0.01, 4);
  LmOptions o;
  o.max_epochs = 40;
  TanhNetwork a = shaped(6), b = shaped(6);
  train_network(a, d.train, d.validation, o);
  train_network(b, d.train, d.validation, o);
  EXPECT_EQ(a.parameters(), b.parameters());
  o.seed = 5;  // a different seed gives different weights
  TanhNetwork c = shaped(6);
  train_network(c, d.train, d.validation, o);
  EXPECT_NE(a.parameters(), c.parameters());
}

TEST(LmTrainer, EarlyStoppingKeepsBestValidationWeights) {
  // Few points, many neurons, much noise: training error keeps falling after validation error
  // has turned; the kept weights are the best on validation, not the last.
  TrainingSamples train(1), val(1);
  FitRng rng(8);
  for (int i = 0; i < 40; ++i) {
    const double x = rng.uniform(-1, 1);
    const double y = x * x + 0.2 * (rng.uniform01() - 0.5);
    (i % 4 == 0 ? val : train).add(&x, y, 1.0, SampleKind::kEquality);
  }
  TanhNetwork net = make_tanh_network(1, 20);
  set_scalings(net, Eigen::VectorXd::Constant(1, -1), Eigen::VectorXd::Constant(1, 1), 0, 1);
  LmOptions o;
  o.restarts = 1;
  o.patience = 5;
  const LmReport r = train_network(net, train, val, o);
  EXPECT_EQ(r.stop_reason, "early_stopping");
  EXPECT_LT(r.best_epoch, r.epochs);  // it ran past its best epoch ...
  EXPECT_GE(r.epochs, std::max(o.min_epochs, o.patience));
  EXPECT_NEAR(samples_rmse(net, val), r.validation_rmse, 1e-12);  // ... and kept the best
  // The kept weights are better on validation than the last ones would have been: rerun the
  // same restart without early stopping for as many epochs and compare.
  TanhNetwork last = make_tanh_network(1, 20);
  last.input_center = net.input_center;
  last.input_scale = net.input_scale;
  last.output_center = net.output_center;
  last.output_scale = net.output_scale;
  LmOptions no_stop = o;
  no_stop.max_epochs = r.epochs;
  no_stop.patience = 1000000;
  train_network(last, train, TrainingSamples(1), no_stop);
  EXPECT_LT(r.validation_rmse, samples_rmse(last, val));
}

TEST(LmTrainer, UpperBoundSamplesKeepTheNetworkBelow) {
  // Fit y = x on x < 0 and only require y <= 0 on x > 0: the fit may not rise above 0 there.
  TrainingSamples train(1);
  for (int i = 0; i <= 100; ++i) {
    const double x = -1.0 + 0.02 * i;
    if (x < 0)
      train.add(&x, x, 1.0, SampleKind::kEquality);
    else
      train.add(&x, 0.0, 1.0, SampleKind::kUpperBound);
  }
  TanhNetwork net = make_tanh_network(1, 4);
  set_scalings(net, Eigen::VectorXd::Constant(1, -1), Eigen::VectorXd::Constant(1, 1), -1, 1);
  LmOptions o;
  train_network(net, train, TrainingSamples(1), o);
  for (int i = 0; i <= 50; ++i) {
    const double x = 0.02 * i;
    EXPECT_LE(net.value(Eigen::VectorXd::Constant(1, x)), 1e-3) << x;
  }
  EXPECT_NEAR(net.value(Eigen::VectorXd::Constant(1, -0.5)), -0.5, 1e-3);
}

// The curvature bounds' residuals are sqrt(w) min(0, d2y/dx_i^2 - c) in normalised units, and
// their Jacobian (the Gauss-Newton rows) matches central finite differences in every weight.
TEST(LmTrainer, CurvatureResidualsAndTheirJacobianMatchFiniteDifferences) {
  TanhNetwork net = make_tanh_network(3, 5);
  set_scalings(net, Eigen::Vector3d(60e6, -4e6, 750), Eigen::Vector3d(92e6, 2e6, 862), 95, 104);
  FitRng rng(21);
  Eigen::VectorXd p(net.parameter_count());
  for (Eigen::Index k = 0; k < p.size(); ++k) p(k) = rng.uniform(-1.5, 1.5);
  net.set_parameters(p);
  CurvatureSamples shape(3, 1);
  for (int j = 0; j < 40; ++j) {
    const double x[3] = {rng.uniform(60e6, 92e6), rng.uniform(-4e6, 2e6), rng.uniform(750, 862)};
    // Half the bounds far above any curvature of this net (active), half far below (inactive).
    shape.add(x, j % 2 == 0 ? 1e-10 : -1e-10, 0.5 + 0.05 * j);
  }
  Eigen::MatrixXd jac;
  const Eigen::VectorXd r = curvature_residuals(net, shape, &jac);
  ASSERT_EQ(r.size(), 40);
  ASSERT_EQ(jac.rows(), 40);
  ASSERT_EQ(jac.cols(), net.parameter_count());
  const double s_b = net.input_scale(1);
  for (int j = 0; j < 40; ++j) {
    const Eigen::Vector3d x(shape.x[3 * j], shape.x[3 * j + 1], shape.x[3 * j + 2]);
    const double d2 = net.eval(x).hessian(1, 1);  // SI
    const double c = shape.min_curvature[static_cast<std::size_t>(j)];
    const double expected = std::sqrt(shape.weight[static_cast<std::size_t>(j)]) *
                            std::min(0.0, d2 - c) * s_b * s_b / net.output_scale;
    EXPECT_NEAR(r(j), expected, 1e-9 * (1.0 + std::abs(expected))) << j;
    if (j % 2 == 0) {
      EXPECT_LT(r(j), 0.0) << j;
    } else {
      EXPECT_EQ(r(j), 0.0) << j;
      EXPECT_EQ(jac.row(j).norm(), 0.0) << j;
    }
  }
  const double h = 1e-6;
  for (Eigen::Index k = 0; k < p.size(); ++k) {
    Eigen::VectorXd up = p, down = p;
    up(k) += h;
    down(k) -= h;
    net.set_parameters(up);
    const Eigen::VectorXd r_up = curvature_residuals(net, shape);
    net.set_parameters(down);
    const Eigen::VectorXd r_down = curvature_residuals(net, shape);
    const Eigen::VectorXd fd = (r_up - r_down) / (2.0 * h);
    EXPECT_LT((fd - jac.col(k)).norm(), 1e-6 * (1.0 + jac.col(k).norm())) << "weight " << k;
  }
  net.set_parameters(p);
}

// The gradient samples' residuals are sqrt(w) (dy_n/dx_n,i - g s_i / s_y): the network's central
// difference in the input, scaled to the network's range; their Jacobian matches central finite
// differences in every weight.
TEST(LmTrainer, GradientResidualsAndTheirJacobianMatchFiniteDifferences) {
  TanhNetwork net = make_tanh_network(3, 5);
  set_scalings(net, Eigen::Vector3d(60e6, -4e6, 750), Eigen::Vector3d(92e6, 2e6, 862), 95, 104);
  FitRng rng(23);
  Eigen::VectorXd p(net.parameter_count());
  for (Eigen::Index k = 0; k < p.size(); ++k) p(k) = rng.uniform(-1.5, 1.5);
  net.set_parameters(p);
  GradientSamples gs(3);
  const double target_scale[3] = {1e-6, 1e-6, 0.05};  // s/J, s/J, s/kg
  for (int j = 0; j < 30; ++j) {
    const double x[3] = {rng.uniform(60e6, 92e6), rng.uniform(-4e6, 2e6), rng.uniform(750, 862)};
    const int i = j % 3;
    gs.add(x, i, rng.uniform(-1.0, 1.0) * target_scale[i], 0.5 + 0.05 * j);
  }
  Eigen::MatrixXd jac;
  const Eigen::VectorXd r = gradient_residuals(net, gs, &jac);
  ASSERT_EQ(r.size(), 30);
  ASSERT_EQ(jac.rows(), 30);
  ASSERT_EQ(jac.cols(), net.parameter_count());
  for (int j = 0; j < 30; ++j) {
    const Eigen::Vector3d x(gs.x[3 * j], gs.x[3 * j + 1], gs.x[3 * j + 2]);
    const auto i = gs.input[static_cast<std::size_t>(j)];
    const double s_i = net.input_scale(i);
    Eigen::Vector3d up = x, down = x;
    up(i) += 1e-5 * s_i;
    down(i) -= 1e-5 * s_i;
    const double fd = (net.value(up) - net.value(down)) / (2e-5 * s_i);  // SI
    const double expected = std::sqrt(gs.weight[static_cast<std::size_t>(j)]) *
                            (fd - gs.target[static_cast<std::size_t>(j)]) * s_i / net.output_scale;
    EXPECT_NEAR(r(j), expected, 1e-6 * (1.0 + std::abs(expected))) << j;
    EXPECT_NE(r(j), 0.0) << j;
  }
  const double h = 1e-6;
  for (Eigen::Index k = 0; k < p.size(); ++k) {
    Eigen::VectorXd up = p, down = p;
    up(k) += h;
    down(k) -= h;
    net.set_parameters(up);
    const Eigen::VectorXd r_up = gradient_residuals(net, gs);
    net.set_parameters(down);
    const Eigen::VectorXd r_down = gradient_residuals(net, gs);
    const Eigen::VectorXd fd = (r_up - r_down) / (2.0 * h);
    EXPECT_LT((fd - jac.col(k)).norm(), 1e-6 * (1.0 + jac.col(k).norm())) << "weight " << k;
  }
  EXPECT_EQ(jac.col(p.size() - 1).norm(), 0.0);  // b2 does not move a derivative
  net.set_parameters(p);
}

// Fitted with its derivatives, a network learns f = sin(x) + 0.5 y^2 from far fewer samples:
// 12 values with gradients against 12 values alone, on the same inputs.
TEST(LmTrainer, GradientSamplesTeachTheShapeBetweenSparseData) {
  FitRng rng(31);
  TrainingSamples train(2), validation(2), clean(2);
  GradientSamples g_train(2), g_validation(2);
  for (int i = 0; i < 16; ++i) {
    const double x[2] = {rng.uniform(-2, 2), rng.uniform(-1, 1)};
    const double f = std::sin(x[0]) + 0.5 * x[1] * x[1];
    const bool val = i % 4 == 0;
    (val ? validation : train).add(x, f, 1.0, SampleKind::kEquality);
    GradientSamples& g = val ? g_validation : g_train;
    g.add(x, 0, std::cos(x[0]), 1.0);
    g.add(x, 1, x[1], 1.0);
  }
  for (int i = 0; i < 400; ++i) {
    const double x[2] = {rng.uniform(-2, 2), rng.uniform(-1, 1)};
    clean.add(x, std::sin(x[0]) + 0.5 * x[1] * x[1], 1.0, SampleKind::kEquality);
  }
  LmOptions o;
  o.seed = 4;
  TanhNetwork plain = shaped(6);
  train_network(plain, train, validation, o);
  TanhNetwork sobolev = shaped(6);
  train_network(sobolev, train, validation, o, CurvatureSamples(2), g_train, g_validation);
  const double e_plain = samples_rmse(plain, clean);
  const double e_sobolev = samples_rmse(sobolev, clean);
  std::printf("[ gradient ] rmse vs truth on 12 samples: values %.4f, with gradients %.4f\n",
              e_plain, e_sobolev);
  EXPECT_LT(e_sobolev, 0.5 * e_plain);
  EXPECT_LT(e_sobolev, 0.05);
}

// Sparse data in y of a function convex in y (f = sin(1.5 x) + 0.1 y^2, 5 values of y, noise):
// a fit without curvature bounds bends the wrong way between the data's y somewhere; with
// d2y/dy^2 >= 0 at collocation points it is convex everywhere in the box, at the same accuracy.
struct ConvexCase {
  TrainingSamples train{2}, validation{2}, clean{2};
  CurvatureSamples shape{2, 1};
};

ConvexCase convex_case() {
  ConvexCase c;
  FitRng rng(5);
  int i = 0;
  for (int a = 0; a < 25; ++a) {
    for (int b = 0; b < 5; ++b, ++i) {
      const double x[2] = {-2.0 + a / 6.0, -1.0 + 0.5 * b};
      const double f = std::sin(1.5 * x[0]) + 0.1 * x[1] * x[1];
      const double y = f + 0.02 * (rng.uniform01() + rng.uniform01() + rng.uniform01() - 1.5);
      (i % 4 == 0 ? c.validation : c.train).add(x, y, 1.0, SampleKind::kEquality);
      c.clean.add(x, f, 1.0, SampleKind::kEquality);
    }
  }
  for (int a = 0; a < 25; ++a)
    for (int b = 0; b <= 20; ++b) {
      const double x[2] = {-2.0 + a / 6.0, -1.0 + 0.1 * b};
      c.shape.add(x, 0.0, 1.0);
    }
  return c;
}

// The smallest d2y/dy^2 over a grid finer than the collocation points.
double min_curvature_in_y(const TanhNetwork& net) {
  double lo = INFINITY;
  for (int a = 0; a <= 80; ++a)
    for (int b = 0; b <= 80; ++b)
      lo = std::min(lo, net.eval(Eigen::Vector2d(-2.0 + a / 20.0, -1.0 + b / 40.0)).hessian(1, 1));
  return lo;
}

TEST(LmTrainer, CurvatureBoundsMakeASparselySampledConvexFunctionConvex) {
  const ConvexCase c = convex_case();
  LmOptions o;
  o.seed = 9;
  auto shaped_net = [] {
    TanhNetwork net = make_tanh_network(2, 12);
    set_scalings(net, Eigen::Vector2d(-2, -1), Eigen::Vector2d(2, 1), -1.0, 1.1);
    return net;
  };
  TanhNetwork plain = shaped_net();
  train_network(plain, c.train, c.validation, o);
  TanhNetwork convex = shaped_net();
  const LmReport r = train_network(convex, c.train, c.validation, o, c.shape);
  const double plain_min = min_curvature_in_y(plain);
  const double convex_min = min_curvature_in_y(convex);
  std::printf(
      "[ curvature] min d2y/dy2: plain %.3f, with bounds %.4f (true 0.2); "
      "rmse vs truth %.4f / %.4f\n",
      plain_min, convex_min, samples_rmse(plain, c.clean), samples_rmse(convex, c.clean));
  EXPECT_LT(plain_min, -0.05);   // the unshaped fit bends the wrong way somewhere
  EXPECT_GT(convex_min, -0.01);  // the shaped one does not (soft bounds: a little slack)
  EXPECT_LT(samples_rmse(convex, c.clean), 0.02);  // and still fits the function
  EXPECT_LT(r.validation_rmse, 0.03);
}

}  // namespace
}  // namespace pitwall::engine
