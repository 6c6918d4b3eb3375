#pragma once
// A feed-forward network with one hidden layer of tanh neurons and one linear output, the
// regressor of the paper's §V (N1, N2 in eq. 58 and N_x in eq. 61). Inputs and output are
// normalised by stored affine scalings, so that the weights are O(1) whatever the SI units:
//   x_n = (x - input_center) / input_scale        (elementwise)
//   y_n = b2 + sum_k w2_k tanh(b1_k + W1_k . x_n)
//   y   = output_center + output_scale * y_n
// A smooth function, so that the race NLP gets exact first and second derivatives.
#include <cmath>
#include <cstddef>

#include <Eigen/Dense>

namespace pitwall::engine {

struct NetworkEval {
  double value = 0.0;
  Eigen::VectorXd gradient;  // dy/dx in SI units of the inputs
  Eigen::MatrixXd hessian;   // d2y/dx2, symmetric
};

struct TanhNetwork {
  Eigen::VectorXd input_center;  // n
  Eigen::VectorXd input_scale;   // n, > 0
  double output_center = 0.0;
  double output_scale = 1.0;  // > 0
  Eigen::MatrixXd w1;         // H x n
  Eigen::VectorXd b1;         // H
  Eigen::VectorXd w2;         // H
  double b2 = 0.0;

  Eigen::Index inputs() const { return w1.cols(); }
  Eigen::Index hidden() const { return w1.rows(); }
  // H * (n + 2) + 1: the weights, packed as [W1_k, b1_k for k = 0..H-1, w2, b2].
  Eigen::Index parameter_count() const { return hidden() * (inputs() + 2) + 1; }

  double value(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  NetworkEval eval(const Eigen::Ref<const Eigen::VectorXd>& x) const;

  // The network on normalised input and output (what training works with).
  double normalised_value(const Eigen::Ref<const Eigen::VectorXd>& x_n) const;
  Eigen::VectorXd normalise_input(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  double normalise_output(double y) const { return (y - output_center) / output_scale; }

  Eigen::VectorXd parameters() const;
  void set_parameters(const Eigen::Ref<const Eigen::VectorXd>& p);
};

// The network's value, gradient dy/dx and Hessian d2y/dx2 in SI units of the inputs at x, for
// N inputs (Eigen::Dynamic: any number, as TanhNetwork::eval). The one evaluation of the
// derivatives: with a fixed N it allocates nothing, as the race NLP evaluates every lap's
// networks at every Ipopt iteration (the map's pieces, engine/map/lap_time_map.hpp).
template <int N>
struct NetworkDerivatives {
  double value = 0.0;
  Eigen::Matrix<double, N, 1> gradient;
  Eigen::Matrix<double, N, N> hessian;  // exactly symmetric, as a Hessian for the NLP must be
};

template <int N>
NetworkDerivatives<N> eval_network(const TanhNetwork& net, const Eigen::Matrix<double, N, 1>& x) {
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;
  const Eigen::Index n = x.size();
  Vector xn = Vector::Zero(n);
  Vector inv_s = Vector::Zero(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    inv_s(i) = 1.0 / net.input_scale(i);
    xn(i) = (x(i) - net.input_center(i)) * inv_s(i);
  }
  // Normalised units: y_n, dy_n/dx_n and the lower triangle of d2y_n/dx_n2 (tanh' = 1 - t^2,
  // tanh'' = -2 t tanh').
  double y = net.b2;
  Vector g = Vector::Zero(n);
  Matrix h = Matrix::Zero(n, n);
  for (Eigen::Index k = 0; k < net.hidden(); ++k) {
    double a = net.b1(k);
    for (Eigen::Index i = 0; i < n; ++i) a += net.w1(k, i) * xn(i);
    const double t = std::tanh(a);
    const double dt = 1.0 - t * t;
    const double w = net.w2(k);
    y += w * t;
    const double wd = w * dt;
    const double wd2 = w * (-2.0 * t * dt);
    for (Eigen::Index i = 0; i < n; ++i) {
      g(i) += wd * net.w1(k, i);
      for (Eigen::Index j = 0; j <= i; ++j) h(i, j) += wd2 * net.w1(k, i) * net.w1(k, j);
    }
  }
  // SI units: the output scaling, and the chain rule through the input scaling
  // (d/dx_i = (1 / s_i) d/dx_n,i).
  NetworkDerivatives<N> out;
  out.value = net.output_center + net.output_scale * y;
  out.gradient = Vector::Zero(n);
  out.hessian = Matrix::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    out.gradient(i) = net.output_scale * g(i) * inv_s(i);
    for (Eigen::Index j = 0; j <= i; ++j) {
      const double v = net.output_scale * h(i, j) * inv_s(i) * inv_s(j);
      out.hessian(i, j) = v;
      out.hessian(j, i) = v;
    }
  }
  return out;
}

// A network of the given shape with zero weights and identity scalings.
TanhNetwork make_tanh_network(Eigen::Index inputs, Eigen::Index hidden);

// Scalings that map the box [lo, hi] of the inputs to [-1, 1] and the output range
// [y_lo, y_hi] to [-1, 1]. A degenerate (zero-width) range gets scale 1 so nothing divides by 0.
void set_scalings(TanhNetwork& net, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                  double y_lo, double y_hi);

// Throws InputError naming `field` when the shapes disagree or a number is not finite.
void validate_network(const TanhNetwork& net, const char* field);

}  // namespace pitwall::engine
