#pragma once
// A racing line of a name race_laps_of does not know: an ellipse (600 m by 300 m half-axes,
// 2.9 km, radii from 150 m), written as a racing-line CSV in a fresh temporary folder.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

namespace pitwall::test {

inline std::filesystem::path unlisted_line_dir() {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("pitwall-unlisted-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "Unlisted.csv";
  if (!fs::exists(file)) {
    std::ofstream out(file);
    out << "# x_m,y_m\n";
    constexpr int n = 580;  // about 5 m apart
    for (int i = 0; i < n; ++i) {
      const double phi = 2.0 * std::numbers::pi * i / n;
      out << 600.0 * std::cos(phi) << "," << 300.0 * std::sin(phi) << "\n";
    }
  }
  return dir;
}

inline std::string unlisted_line() {
  return (unlisted_line_dir() / "Unlisted.csv").string();
}

}  // namespace pitwall::test
