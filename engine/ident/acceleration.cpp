#include "engine/ident/acceleration.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace pitwall::engine::ident {

SmoothedTrace smooth_speed_trace(const std::vector<double>& time_s,
                                 const std::vector<double>& speed_mps, double half_window_s) {
  const std::size_t n = time_s.size();
  SmoothedTrace out;
  out.speed_mps.resize(n);
  out.acceleration_mps2.resize(n);
  constexpr std::size_t kMinPoints = 4;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t lo = i, hi = i;
    while (lo > 0 && time_s[i] - time_s[lo - 1] <= half_window_s) --lo;
    while (hi + 1 < n && time_s[hi + 1] - time_s[i] <= half_window_s) ++hi;
    while (hi - lo + 1 < kMinPoints && (lo > 0 || hi + 1 < n)) {
      const double left = lo > 0 ? time_s[i] - time_s[lo - 1] : INFINITY;
      const double right = hi + 1 < n ? time_s[hi + 1] - time_s[i] : INFINITY;
      if (left <= right)
        --lo;
      else
        ++hi;
    }
    double reach = 0.0;
    for (std::size_t j = lo; j <= hi; ++j) reach = std::max(reach, std::abs(time_s[j] - time_s[i]));
    reach = std::max(reach, half_window_s) * 1.0001;
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    for (std::size_t j = lo; j <= hi; ++j) {
      const double dt = time_s[j] - time_s[i];
      const double u = std::abs(dt) / reach;
      const double w = std::pow(1.0 - u * u * u, 3);  // tricube
      const Eigen::Vector3d row(1.0, dt, dt * dt);
      ata += w * row * row.transpose();
      atb += w * row * speed_mps[j];
    }
    const Eigen::Vector3d c = ata.ldlt().solve(atb);
    out.speed_mps[i] = c[0];
    out.acceleration_mps2[i] = c[1];
  }
  return out;
}

}  // namespace pitwall::engine::ident
