#pragma once
// A feed-forward network with one hidden layer of tanh neurons and one linear output, the
// regressor of the paper's §V (N1, N2 in eq. 58 and N_x in eq. 61). Inputs and output are
// normalised by stored affine scalings, so that the weights are O(1) whatever the SI units:
//   x_n = (x - input_center) / input_scale        (elementwise)
//   y_n = b2 + sum_k w2_k tanh(b1_k + W1_k . x_n)
//   y   = output_center + output_scale * y_n
// A smooth function, so that the race NLP gets exact first and second derivatives.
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

// A network of the given shape with zero weights and identity scalings.
TanhNetwork make_tanh_network(Eigen::Index inputs, Eigen::Index hidden);

// Scalings that map the box [lo, hi] of the inputs to [-1, 1] and the output range
// [y_lo, y_hi] to [-1, 1]. A degenerate (zero-width) range gets scale 1 so nothing divides by 0.
void set_scalings(TanhNetwork& net, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                  double y_lo, double y_hi);

// Throws InputError naming `field` when the shapes disagree or a number is not finite.
void validate_network(const TanhNetwork& net, const char* field);

}  // namespace pitwall::engine
