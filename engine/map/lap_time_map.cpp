#include "engine/map/lap_time_map.hpp"

#include <algorithm>
#include <cmath>

namespace pitwall::engine {

bool InputRange::contains(double v) const {
  const double tol = 1e-9 * std::max(std::abs(max - min), std::max(std::abs(min), std::abs(max)));
  return v >= min - tol && v <= max + tol;
}

const InputRange& MapRanges::operator[](int i) const {
  switch (i) {
    case 0:
      return fuel_j;
    case 1:
      return battery_delta_j;
    case 2:
      return mass_kg;
    default:
      return battery_init_j;
  }
}

PieceEval BatteryCorrection::eval(const MapInput& in) const {
  PieceEval out;
  if (!enabled) {
    out.value = kDisabledCorrection_s;
    return out;
  }
  out.value = kappa_s_per_j * in.battery_init_j;
  out.gradient(3) = kappa_s_per_j;
  if (zeta.inputs() == kZetaPaperInputs) {
    const NetworkDerivatives<1> z =
        eval_network<1>(zeta, Eigen::Matrix<double, 1, 1>(in.battery_delta_j));
    out.value += z.value;
    out.gradient(1) = z.gradient(0);
    out.hessian(1, 1) = z.hessian(0, 0);
    return out;
  }
  // ζ_x(ΔE_f, ΔE_b, E_b,init): the map's inputs 0, 1 and 3.
  const NetworkDerivatives<3> z =
      eval_network<3>(zeta, Eigen::Vector3d(in.fuel_j, in.battery_delta_j, in.battery_init_j));
  constexpr int kAt[3] = {0, 1, 3};
  out.value += z.value;
  for (int a = 0; a < 3; ++a) {
    out.gradient(kAt[a]) += z.gradient(a);
    for (int b = 0; b < 3; ++b) out.hessian(kAt[a], kAt[b]) = z.hessian(a, b);
  }
  return out;
}

double BatteryCorrection::value(const MapInput& in) const {
  if (!enabled) return kDisabledCorrection_s;
  const double linear = kappa_s_per_j * in.battery_init_j;
  if (zeta.inputs() == kZetaPaperInputs)
    return linear + zeta.value(Eigen::VectorXd::Constant(1, in.battery_delta_j));
  return linear + zeta.value(Eigen::Vector3d(in.fuel_j, in.battery_delta_j, in.battery_init_j));
}

PieceEval nominal_piece(const TanhNetwork& net, const MapInput& in) {
  const NetworkDerivatives<3> e =
      eval_network<3>(net, Eigen::Vector3d(in.fuel_j, in.battery_delta_j, in.mass_kg));
  PieceEval out;
  out.value = e.value;
  out.gradient.head<3>() = e.gradient;
  out.hessian.topLeftCorner<3, 3>() = e.hessian;
  return out;
}

std::vector<std::string> out_of_range_inputs(const MapRanges& ranges, const MapInput& in) {
  std::vector<std::string> out;
  const Eigen::Vector4d v = in.vector();
  for (int i = 0; i < kMapInputs; ++i)
    if (!std::isfinite(v(i)) || !ranges[i].contains(v(i))) out.emplace_back(kMapInputNames[i]);
  return out;
}

MapEval evaluate_map(const LapTimeMap& map, const MapInput& in) {
  MapEval out;
  out.n1 = nominal_piece(map.n1, in);
  out.n2 = nominal_piece(map.n2, in);
  out.lower = map.lower.eval(in);
  out.upper = map.upper.eval(in);
  out.nominal = out.n1.value >= out.n2.value ? out.n1 : out.n2;
  // ΔT_b = max{0, lower, upper}: the zero piece has zero derivatives.
  PieceEval correction;
  if (out.lower.value > correction.value) correction = out.lower;
  if (out.upper.value > correction.value) correction = out.upper;
  out.battery_correction_s = correction.value;
  out.total.value = out.nominal.value + correction.value;
  out.total.gradient = out.nominal.gradient + correction.gradient;
  out.total.hessian = out.nominal.hessian + correction.hessian;
  out.lap_time_s = out.total.value;
  out.out_of_range = out_of_range_inputs(map.ranges, in);
  out.in_range = out.out_of_range.empty();
  return out;
}

double nominal_lap_time_s(const LapTimeMap& map, double fuel_j, double battery_delta_j,
                          double mass_kg) {
  const Eigen::Vector3d x(fuel_j, battery_delta_j, mass_kg);
  return std::max(map.n1.value(x), map.n2.value(x));
}

double map_lap_time_s(const LapTimeMap& map, const MapInput& in) {
  const double correction = std::max({0.0, map.lower.value(in), map.upper.value(in)});
  return nominal_lap_time_s(map, in.fuel_j, in.battery_delta_j, in.mass_kg) + correction;
}

}  // namespace pitwall::engine
