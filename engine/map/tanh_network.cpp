#include "engine/map/tanh_network.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "engine/model/error.hpp"

namespace pitwall::engine {

Eigen::VectorXd TanhNetwork::normalise_input(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  return ((x - input_center).array() / input_scale.array()).matrix();
}

double TanhNetwork::normalised_value(const Eigen::Ref<const Eigen::VectorXd>& x_n) const {
  const Eigen::VectorXd a = w1 * x_n + b1;
  return b2 + w2.dot(a.array().tanh().matrix());
}

double TanhNetwork::value(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  return output_center + output_scale * normalised_value(normalise_input(x));
}

NetworkEval TanhNetwork::eval(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  const Eigen::VectorXd in = x;
  NetworkDerivatives<Eigen::Dynamic> d = eval_network<Eigen::Dynamic>(*this, in);
  return {d.value, std::move(d.gradient), std::move(d.hessian)};
}

Eigen::VectorXd TanhNetwork::parameters() const {
  const Eigen::Index n = inputs();
  const Eigen::Index h = hidden();
  Eigen::VectorXd p(parameter_count());
  for (Eigen::Index k = 0; k < h; ++k) {
    p.segment(k * (n + 1), n) = w1.row(k).transpose();
    p(k * (n + 1) + n) = b1(k);
  }
  p.segment(h * (n + 1), h) = w2;
  p(h * (n + 2)) = b2;
  return p;
}

void TanhNetwork::set_parameters(const Eigen::Ref<const Eigen::VectorXd>& p) {
  const Eigen::Index n = inputs();
  const Eigen::Index h = hidden();
  for (Eigen::Index k = 0; k < h; ++k) {
    w1.row(k) = p.segment(k * (n + 1), n).transpose();
    b1(k) = p(k * (n + 1) + n);
  }
  w2 = p.segment(h * (n + 1), h);
  b2 = p(h * (n + 2));
}

TanhNetwork make_tanh_network(Eigen::Index inputs, Eigen::Index hidden) {
  TanhNetwork net;
  net.input_center = Eigen::VectorXd::Zero(inputs);
  net.input_scale = Eigen::VectorXd::Ones(inputs);
  net.w1 = Eigen::MatrixXd::Zero(hidden, inputs);
  net.b1 = Eigen::VectorXd::Zero(hidden);
  net.w2 = Eigen::VectorXd::Zero(hidden);
  return net;
}

namespace {
double half_width(double lo, double hi) {
  const double s = 0.5 * (hi - lo);
  return s > 0.0 && std::isfinite(s) ? s : 1.0;
}
}  // namespace

void set_scalings(TanhNetwork& net, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                  double y_lo, double y_hi) {
  net.input_center = 0.5 * (lo + hi);
  net.input_scale.resize(lo.size());
  for (Eigen::Index i = 0; i < lo.size(); ++i) net.input_scale(i) = half_width(lo(i), hi(i));
  net.output_center = 0.5 * (y_lo + y_hi);
  net.output_scale = half_width(y_lo, y_hi);
}

void validate_network(const TanhNetwork& net, const char* field) {
  const std::string f = field;
  const Eigen::Index n = net.inputs();
  const Eigen::Index h = net.hidden();
  if (n < 1 || h < 1)
    throw InputError(f, "network needs at least one input and one neuron", ">= 1");
  if (net.input_center.size() != n || net.input_scale.size() != n)
    throw InputError(f, "input scalings must have one entry per input", std::to_string(n));
  if (net.b1.size() != h || net.w2.size() != h)
    throw InputError(f, "b1 and w2 must have one entry per hidden neuron", std::to_string(h));
  const bool finite = net.input_center.allFinite() && net.input_scale.allFinite() &&
                      net.w1.allFinite() && net.b1.allFinite() && net.w2.allFinite() &&
                      std::isfinite(net.b2) && std::isfinite(net.output_center) &&
                      std::isfinite(net.output_scale);
  if (!finite) throw InputError(f, "weights and scalings must be finite");
  if ((net.input_scale.array() <= 0.0).any() || !(net.output_scale > 0.0))
    throw InputError(f, "scalings must be positive", "> 0");
}

}  // namespace pitwall::engine
