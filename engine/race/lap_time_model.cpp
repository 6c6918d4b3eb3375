#include "engine/race/lap_time_model.hpp"

#include <algorithm>
#include <cmath>

#include "engine/model/error.hpp"

namespace pitwall::engine {

double LapPieces::nominal_s() const {
  double v = nominal[0].value;
  for (int j = 1; j < nominal_count; ++j) v = std::max(v, nominal[j].value);
  return v;
}

double LapPieces::correction_s() const {
  double v = 0.0;
  for (int j = 0; j < correction_count; ++j) v = std::max(v, correction[j].value);
  return v;
}

double LapTimeModel::lap_time_s(const MapInput& in) const {
  LapPieces p;
  evaluate(in, p);
  return p.lap_time_s();
}

namespace {

// TanhNetwork::eval without heap allocations (the race NLP evaluates every lap's networks at
// every Ipopt iteration). Same formulas; `in` holds the network's inputs in SI units, and the
// result lands in the rows/columns `index` of a four-input piece.
template <int N>
void eval_network(const TanhNetwork& net, const std::array<double, N>& in,
                  const std::array<int, N>& index, PieceEval& out) {
  std::array<double, N> xn{};
  std::array<double, N> inv_s{};
  for (int i = 0; i < N; ++i) {
    inv_s[i] = 1.0 / net.input_scale(i);
    xn[i] = (in[i] - net.input_center(i)) * inv_s[i];
  }
  double y = net.b2;
  std::array<double, N> g{};
  std::array<double, N * N> h{};
  const Eigen::Index hidden = net.hidden();
  for (Eigen::Index k = 0; k < hidden; ++k) {
    double a = net.b1(k);
    for (int i = 0; i < N; ++i) a += net.w1(k, i) * xn[i];
    const double t = std::tanh(a);
    const double dt = 1.0 - t * t;
    const double w = net.w2(k);
    y += w * t;
    const double wd = w * dt;
    const double wd2 = w * (-2.0 * t * dt);
    for (int i = 0; i < N; ++i) {
      g[i] += wd * net.w1(k, i);
      for (int j = 0; j <= i; ++j) h[i * N + j] += wd2 * net.w1(k, i) * net.w1(k, j);
    }
  }
  out.value = net.output_center + net.output_scale * y;
  out.gradient.setZero();
  out.hessian.setZero();
  for (int i = 0; i < N; ++i) {
    out.gradient(index[i]) = net.output_scale * g[i] * inv_s[i];
    for (int j = 0; j <= i; ++j) {
      const double v = net.output_scale * h[i * N + j] * inv_s[i] * inv_s[j];
      out.hessian(index[i], index[j]) = v;
      out.hessian(index[j], index[i]) = v;
    }
  }
}

void check_network(const TanhNetwork& net, Eigen::Index inputs, const char* field) {
  validate_network(net, field);
  if (net.inputs() != inputs || net.hidden() < 1)
    throw InputError(field,
                     "network has " + std::to_string(net.inputs()) + " inputs and " +
                         std::to_string(net.hidden()) + " neurons",
                     std::to_string(inputs) + " inputs, >= 1 neuron");
}

}  // namespace

MapLapTimeModel::MapLapTimeModel(LapTimeMap map) : map_(std::move(map)) {
  check_network(map_.n1, 3, "map.n1");
  check_network(map_.n2, 3, "map.n2");
  const BatteryCorrection* corr[2] = {&map_.lower, &map_.upper};
  const char* names[2] = {"map.lower.zeta", "map.upper.zeta"};
  for (int c = 0; c < 2; ++c) {
    if (!corr[c]->enabled) continue;
    check_network(corr[c]->zeta, 1, names[c]);
    if (!std::isfinite(corr[c]->kappa_s_per_j))
      throw InputError(c == 0 ? "map.lower.kappa_s_per_j" : "map.upper.kappa_s_per_j",
                       "not finite");
    enabled_[corrections_++] = c;
  }
  for (int i = 0; i < kMapInputs; ++i) {
    const InputRange& r = map_.ranges[i];
    if (!std::isfinite(r.min) || !std::isfinite(r.max) || r.min > r.max)
      throw InputError(std::string("map.ranges.") + kMapInputNames[i],
                       "range [" + std::to_string(r.min) + ", " + std::to_string(r.max) +
                           "] is empty or not finite",
                       "finite min <= max");
  }
}

void MapLapTimeModel::evaluate(const MapInput& in, LapPieces& out) const {
  out.nominal_count = 2;
  out.correction_count = corrections_;
  const std::array<double, 3> x{in.fuel_j, in.battery_delta_j, in.mass_kg};
  const std::array<int, 3> idx{0, 1, 2};
  eval_network<3>(map_.n1, x, idx, out.nominal[0]);
  eval_network<3>(map_.n2, x, idx, out.nominal[1]);
  const BatteryCorrection* corr[2] = {&map_.lower, &map_.upper};
  for (int j = 0; j < corrections_; ++j) {
    const BatteryCorrection& c = *corr[enabled_[j]];
    PieceEval& p = out.correction[j];
    eval_network<1>(c.zeta, {in.battery_delta_j}, {1}, p);  // ζ_x(ΔE_b) (61)
    p.value += c.kappa_s_per_j * in.battery_init_j;         // + κ_x E_b,init (59)-(60)
    p.gradient(3) = c.kappa_s_per_j;
  }
}

LapTimeModelPtr make_map_model(LapTimeMap map) {
  return std::make_shared<const MapLapTimeModel>(std::move(map));
}

}  // namespace pitwall::engine
