#pragma once
// Shared helpers for the track tests: synthetic closed lines and their CSV text.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "engine/track/raceline.hpp"

namespace pitwall::test {

// A circle of radius r sampled at n points, counter-clockwise (left turn) unless clockwise.
inline engine::track::Raceline circle_line(double radius_m, std::size_t n, bool clockwise = false,
                                           double noise_m = 0.0, std::uint32_t seed = 1) {
  engine::track::Raceline line;
  line.source = "circle";
  std::mt19937 gen(seed);  // raw mt19937 output is specified by the standard: reproducible
  for (std::size_t j = 0; j < n; ++j) {
    const double a = 2.0 * std::numbers::pi * static_cast<double>(j) / static_cast<double>(n);
    const double u = static_cast<double>(gen()) / 4294967296.0 - 0.5;  // uniform [-0.5, 0.5)
    const double r = radius_m + 2.0 * noise_m * u;                     // |noise| <= noise_m
    line.x_m.push_back(r * std::cos(a));
    line.y_m.push_back((clockwise ? -1.0 : 1.0) * r * std::sin(a));
    line.file_line.push_back(j + 2);
  }
  return line;
}

// A stadium (two straights of length l joined by two semicircles of radius r), counter-
// clockwise, starting at the beginning of the lower straight, points about step apart.
inline engine::track::Raceline stadium_line(double straight_m, double radius_m, double step_m) {
  engine::track::Raceline line;
  line.source = "stadium";
  const double arc = std::numbers::pi * radius_m;
  const double total = 2.0 * (straight_m + arc);
  const auto n = static_cast<std::size_t>(std::round(total / step_m));
  for (std::size_t j = 0; j < n; ++j) {
    double s = total * static_cast<double>(j) / static_cast<double>(n);
    double x = 0.0, y = 0.0;
    if (s < straight_m) {
      x = s, y = -radius_m;
    } else if ((s -= straight_m) < arc) {
      const double a = -std::numbers::pi / 2 + s / radius_m;
      x = straight_m + radius_m * std::cos(a), y = radius_m * std::sin(a);
    } else if ((s -= arc) < straight_m) {
      x = straight_m - s, y = radius_m;
    } else {
      s -= straight_m;
      const double a = std::numbers::pi / 2 + s / radius_m;
      x = radius_m * std::cos(a), y = radius_m * std::sin(a);
    }
    line.x_m.push_back(x);
    line.y_m.push_back(y);
    line.file_line.push_back(j + 2);
  }
  return line;
}

inline std::string to_csv(const engine::track::Raceline& line) {
  std::string text = "# x_m,y_m\n";
  char buf[96];
  for (std::size_t j = 0; j < line.size(); ++j) {
    std::snprintf(buf, sizeof buf, "%.6f,%.6f\n", line.x_m[j], line.y_m[j]);
    text += buf;
  }
  return text;
}

}  // namespace pitwall::test
