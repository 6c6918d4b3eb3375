// The Levenberg-Marquardt trainer: recovers known smooth functions to the noise level, keeps
// one-sided (hinge) samples on their side, and is deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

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

}  // namespace
}  // namespace pitwall::engine
