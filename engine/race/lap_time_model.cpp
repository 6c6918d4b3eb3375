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
    check_network(
        corr[c]->zeta,
        corr[c]->zeta.inputs() == kZetaNetworkInputs ? kZetaNetworkInputs : kZetaPaperInputs,
        names[c]);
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
  out.nominal[0] = nominal_piece(map_.n1, in);  // N1, N2 (58)
  out.nominal[1] = nominal_piece(map_.n2, in);
  const BatteryCorrection* corr[2] = {&map_.lower, &map_.upper};
  for (int j = 0; j < corrections_; ++j) {
    // κ_x E_b,init + ζ_x (59)-(61)
    out.correction[j] = corr[enabled_[j]]->eval(in);
  }
}

LapTimeModelPtr make_map_model(LapTimeMap map) {
  return std::make_shared<const MapLapTimeModel>(std::move(map));
}

}  // namespace pitwall::engine
