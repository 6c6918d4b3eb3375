// TanhNetwork: analytic gradient and Hessian against central finite differences, parameter
// packing, and scalings.
#include <gtest/gtest.h>

#include "engine/map/rng.hpp"
#include "engine/map/tanh_network.hpp"
#include "engine/model/error.hpp"

namespace pitwall::engine {
namespace {

TanhNetwork random_network(Eigen::Index n, Eigen::Index h, std::uint64_t seed) {
  TanhNetwork net = make_tanh_network(n, h);
  FitRng rng(seed);
  Eigen::VectorXd lo(n), hi(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    lo(i) = rng.uniform(-1e6, 0.0);
    hi(i) = lo(i) + rng.uniform(1e3, 1e7);
  }
  set_scalings(net, lo, hi, 90.0, 100.0);
  Eigen::VectorXd p(net.parameter_count());
  for (Eigen::Index k = 0; k < p.size(); ++k) p(k) = rng.uniform(-1.5, 1.5);
  net.set_parameters(p);
  return net;
}

TEST(TanhNetwork, GradientAndHessianMatchFiniteDifferences) {
  for (Eigen::Index n : {1, 3, 4}) {
    const TanhNetwork net = random_network(n, 7, 42 + static_cast<std::uint64_t>(n));
    FitRng rng(99);
    for (int trial = 0; trial < 5; ++trial) {
      Eigen::VectorXd x(n);
      for (Eigen::Index i = 0; i < n; ++i)
        x(i) = net.input_center(i) + rng.uniform(-1.2, 1.2) * net.input_scale(i);
      const NetworkEval e = net.eval(x);
      EXPECT_DOUBLE_EQ(e.value, net.value(x));
      for (Eigen::Index i = 0; i < n; ++i) {
        const double h = 1e-4 * net.input_scale(i);
        Eigen::VectorXd xp = x, xm = x;
        xp(i) += h;
        xm(i) -= h;
        const double fd = (net.value(xp) - net.value(xm)) / (2 * h);
        EXPECT_NEAR(e.gradient(i), fd, 1e-6 * std::max(1.0, std::abs(fd)))
            << "n=" << n << " i=" << i;
        const Eigen::VectorXd gfd = (net.eval(xp).gradient - net.eval(xm).gradient) / (2 * h);
        for (Eigen::Index j = 0; j < n; ++j) {
          const double scale =
              1e-6 * std::max(1.0, std::abs(gfd(j))) + 1e-7 * std::abs(e.hessian(i, j));
          EXPECT_NEAR(e.hessian(i, j), gfd(j), scale + 1e-18) << "n=" << n << " " << i << j;
          EXPECT_DOUBLE_EQ(e.hessian(i, j), e.hessian(j, i));
        }
      }
    }
  }
}

TEST(TanhNetwork, ParametersRoundTrip) {
  TanhNetwork net = random_network(3, 5, 1);
  const Eigen::VectorXd p = net.parameters();
  EXPECT_EQ(p.size(), 5 * (3 + 2) + 1);
  TanhNetwork other = make_tanh_network(3, 5);
  other.input_center = net.input_center;
  other.input_scale = net.input_scale;
  other.output_center = net.output_center;
  other.output_scale = net.output_scale;
  other.set_parameters(p);
  const Eigen::Vector3d x = net.input_center + 0.3 * net.input_scale;
  EXPECT_EQ(other.value(x), net.value(x));
  EXPECT_EQ(other.parameters(), p);
}

TEST(TanhNetwork, ScalingsMapBoxToUnit) {
  TanhNetwork net = make_tanh_network(2, 1);
  set_scalings(net, Eigen::Vector2d(10.0, 5.0), Eigen::Vector2d(30.0, 5.0), 90.0, 110.0);
  EXPECT_DOUBLE_EQ(net.normalise_input(Eigen::Vector2d(30.0, 5.0))(0), 1.0);
  EXPECT_DOUBLE_EQ(net.input_scale(1), 1.0);  // zero-width input: scale 1, no division by 0
  EXPECT_DOUBLE_EQ(net.normalise_output(90.0), -1.0);
}

TEST(TanhNetwork, ValidationNamesTheField) {
  TanhNetwork net = random_network(2, 3, 5);
  net.input_scale(0) = 0.0;
  try {
    validate_network(net, "nominal.n1");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.problems().front().field, "nominal.n1");
  }
}

}  // namespace
}  // namespace pitwall::engine
