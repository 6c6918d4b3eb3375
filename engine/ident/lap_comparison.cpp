#include "engine/ident/lap_comparison.hpp"

#include <algorithm>
#include <cmath>

#include "engine/ident/alignment.hpp"
#include "engine/model/golden_section.hpp"
#include "engine/qss/apexes.hpp"

namespace pitwall::engine::ident {

std::vector<std::size_t> measured_corners(const MeasuredLap& lap, double prominence_mps) {
  return qss::find_apexes(lap.speed_mps, prominence_mps);
}

LapComparison compare_lap(const MeasuredLap& lap, const std::vector<double>& s_on_line,
                          const std::vector<std::size_t>& corners, const ModelTrace& model) {
  LapComparison c;
  const std::size_t n = lap.speed_mps.size();
  c.s_m = s_on_line;
  for (double& s : c.s_m) s = wrap_on_line(s, model.length_m);
  c.measured_mps = lap.speed_mps;
  c.model_mps.resize(n);
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    c.model_mps[j] = periodic_interpolate(model.s_m, model.v_mps, model.length_m, c.s_m[j]);
    const double d = c.model_mps[j] - lap.speed_mps[j];
    sum += d;
    sum2 += d * d;
  }
  c.speed_bias_mps = sum / static_cast<double>(n);
  c.speed_rms_mps = std::sqrt(sum2 / static_cast<double>(n));
  c.top_speed_measured_mps = *std::max_element(lap.speed_mps.begin(), lap.speed_mps.end());
  c.top_speed_model_mps = *std::max_element(model.v_mps.begin(), model.v_mps.end());
  c.lap_time_measured_s = lap.lap_time_s;
  c.lap_time_model_s = model.lap_time_s;
  // The model's corner speed is its local speed minimum nearest to the measured one (within
  // kCornerSearchM), not the lowest speed nearby: two corners 90 m apart would otherwise share
  // the slower one's minimum. Without a local minimum nearby, the model's speed at that place.
  const std::size_t m = model.s_m.size();
  std::vector<std::size_t> minima;
  for (std::size_t i = 0; i < m; ++i) {
    const double prev = model.v_mps[(i + m - 1) % m], next = model.v_mps[(i + 1) % m];
    if (model.v_mps[i] <= prev && model.v_mps[i] < next) minima.push_back(i);
  }
  for (const std::size_t k : corners) {
    CornerComparison corner;
    corner.s_m = c.s_m[k];
    corner.measured_mps = lap.speed_mps[k];
    corner.model_mps = periodic_interpolate(model.s_m, model.v_mps, model.length_m, corner.s_m);
    double nearest = kCornerSearchM;
    for (const std::size_t i : minima) {
      double d = std::abs(model.s_m[i] - corner.s_m);
      d = std::min(d, model.length_m - d);
      if (d <= nearest) {
        nearest = d;
        corner.model_mps = model.v_mps[i];
      }
    }
    c.corners.push_back(corner);
  }
  return c;
}

std::size_t residual_count(std::size_t samples, std::size_t corners) {
  return samples + corners + 1;
}

std::vector<double> weighted_residuals(const LapComparison& comparison,
                                       const ResidualWeights& weights) {
  std::vector<double> r;
  r.reserve(residual_count(comparison.measured_mps.size(), comparison.corners.size()));
  for (std::size_t j = 0; j < comparison.measured_mps.size(); ++j)
    r.push_back(comparison.model_mps[j] - comparison.measured_mps[j]);
  for (const auto& corner : comparison.corners)
    r.push_back(weights.corner * (corner.model_mps - corner.measured_mps));
  r.push_back(weights.top_speed *
              (comparison.top_speed_model_mps - comparison.top_speed_measured_mps));
  return r;
}

double best_shift_change(const MeasuredLap& lap, const std::vector<double>& s_on_line,
                         const std::vector<std::size_t>& corners, const ModelTrace& model,
                         const ResidualWeights& weights, double max_change_m) {
  auto cost = [&](double shift) {
    std::vector<double> s(s_on_line);
    for (double& v : s) v += shift;
    double sum = 0.0;
    for (const double r : weighted_residuals(compare_lap(lap, s, corners, model), weights))
      sum += r * r;
    return sum;
  };
  constexpr double kGridM = 0.5;
  double best = 0.0, best_cost = cost(0.0);
  for (double shift = -max_change_m; shift <= max_change_m + 1e-9; shift += kGridM) {
    const double c = cost(shift);
    if (c < best_cost) {
      best_cost = c;
      best = shift;
    }
  }
  const double refined = golden_section_minimum(cost, best - kGridM, best + kGridM, 1e-3);
  return cost(refined) < best_cost ? refined : best;
}

}  // namespace pitwall::engine::ident
