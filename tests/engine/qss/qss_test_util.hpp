#pragma once
// Test tracks and cars for the QSS tests: tracks built directly as engine::Track (a circle, a
// straight loop), and the public car from data/cars.
#include <cmath>
#include <numbers>
#include <string>

#include "api/car_io.hpp"
#include "engine/model/track.hpp"

namespace pitwall::test {

// A closed loop of n samples at spacing length / n with the given curvature everywhere.
inline engine::Track uniform_track(const std::string& name, double length_m, double curvature,
                                   double target_step_m = 5.0) {
  engine::Track t;
  t.name = name;
  t.length_m = length_m;
  const auto n = static_cast<std::size_t>(std::lround(length_m / target_step_m));
  t.step_m = length_m / static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    t.s_m.push_back(static_cast<double>(i) * t.step_m);
    t.curvature_per_m.push_back(curvature);
    t.slope_rad.push_back(0.0);
  }
  return t;
}

inline engine::Track circle(double radius_m) {
  return uniform_track("circle", 2.0 * std::numbers::pi * radius_m, 1.0 / radius_m);
}

inline engine::Car public_car() {
  return api::resolve_car("f1-2021-public", "car");
}
inline engine::Regulations hybrid_rules() {
  return api::resolve_regulations("f1-2014-2021", "regulations");
}

}  // namespace pitwall::test
