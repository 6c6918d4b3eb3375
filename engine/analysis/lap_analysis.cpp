#include "engine/analysis/lap_analysis.hpp"

#include <algorithm>
#include <cmath>

#include "engine/qss/apexes.hpp"

namespace pitwall::engine {
namespace {

double friction_brake_w(const LapTrajectory& tr, std::size_t i) {
  return tr.p_brake_front_w[i] + tr.p_brake_rear_w[i];
}

}  // namespace

std::vector<bool> corner_or_braking_mask(const Track& track, const LapTrajectory& tr) {
  const std::size_t n = tr.s_m.size();
  std::vector<bool> mask(n, false);
  const bool has_curvature = track.curvature_per_m.size() == n;
  for (std::size_t i = 0; i < n; ++i) {
    const bool braking = friction_brake_w(tr, i) > kBrakingPowerW;
    const bool corner = has_curvature && std::abs(track.curvature_per_m[i]) > 1.0 / kCornerRadiusM;
    mask[i] = braking || corner;
  }
  const double step = n > 1 ? tr.s_m[1] - tr.s_m[0] : 1.0;
  const std::size_t max_gap = static_cast<std::size_t>(std::max(1.0, kZoneGapM / step));
  for (std::size_t i = 0; i < n;) {
    if (mask[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && !mask[j]) ++j;
    if (i > 0 && j < n && j - i <= max_gap) {
      for (std::size_t k = i; k < j; ++k) mask[k] = true;
    }
    i = j;
  }
  return mask;
}

bool is_lift_and_coast(const LapTrajectory& tr, const std::vector<bool>& corner, std::size_t i) {
  return !corner[i] && tr.p_e_w[i] <= 0.0 && friction_brake_w(tr, i) < kBrakingPowerW;
}

std::vector<bool> lift_and_coast_mask(const Track& track, const LapTrajectory& tr) {
  const std::vector<bool> corner = corner_or_braking_mask(track, tr);
  std::vector<bool> coast(tr.s_m.size());
  for (std::size_t i = 0; i < coast.size(); ++i) coast[i] = is_lift_and_coast(tr, corner, i);
  return coast;
}

double lift_and_coast_m(const Track& track, const LapTrajectory& tr) {
  const std::vector<bool> coast = lift_and_coast_mask(track, tr);
  double m = 0.0;
  const std::size_t n = tr.s_m.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double ds = (i + 1 < n ? tr.s_m[i + 1] : track.length_m) - tr.s_m[i];
    if (coast[i]) m += ds;
  }
  return m;
}

FullPowerDistances full_power_distances(const Track& track, const LapTrajectory& tr,
                                        double fuel_power_max_w) {
  FullPowerDistances out;
  const std::size_t n = tr.s_m.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (!(tr.p_f_w[i] >= kFullPowerFraction * fuel_power_max_w)) continue;
    const double ds = (i + 1 < n ? tr.s_m[i + 1] : track.length_m) - tr.s_m[i];
    out.full_power_m += ds;
    if (tr.p_k_w[i] < kHarvestPowerW) out.full_power_harvest_m += ds;
  }
  return out;
}

std::vector<LapCorner> lap_corners(const LapTrajectory& tr) {
  std::vector<LapCorner> out;
  // Fewer than three nodes, or a lap at constant speed (a circle), have no corner to speak of.
  const auto [lo, hi] = std::minmax_element(tr.v_mps.begin(), tr.v_mps.end());
  if (tr.v_mps.size() < 3 || *lo == *hi) return out;
  for (const std::size_t i :
       qss::find_apexes(tr.v_mps, kCornerProminenceMps, qss::FlatApex::kLast)) {
    out.push_back({tr.s_m[i], tr.v_mps[i]});
  }
  return out;
}

}  // namespace pitwall::engine
