#pragma once
// The adaptive-build tests' scratch folder (an empty map cache in it as PITWALL_CACHE_DIR) and
// their box: a small grid on the falling branch (76-84 MJ) around the default car's nominal lap,
// whose solves on a coarse step take a few tenths of a second.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace pitwall::api::test {

// Creates `dir` afresh with a cache in it and `dir`/grid.json; returns the grid's path.
inline std::filesystem::path make_adaptive_test_box(const std::filesystem::path& dir) {
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  ::setenv("PITWALL_CACHE_DIR", (dir / "cache").c_str(), 1);
  std::ofstream(dir / "grid.json") << R"({
      "name": "box",
      "nominal": {"fuel_mj": [76, 84], "battery_delta_mj": [-1, 1], "mass_kg": [790, 810]},
      "battery": {"fuel_mj": [80], "battery_delta_mj": [0, 1], "mass_kg": [800],
                  "battery_init_mj": [1, 3]}})";
  return dir / "grid.json";
}

}  // namespace pitwall::api::test
