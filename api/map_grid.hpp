#pragma once
// Map grids (paper §V): which lap solves a map build runs. A grid file
// (data/grids/NAME.json) gives two data sets, as the paper does:
//   "nominal": the lap solver without battery path bounds, features ΔE_f, ΔE_b, m;
//   "battery": with the path bounds (40)-(41), adding E_b,init.
// Each axis is a list whose items are numbers or ranges {"from", "to", "count"} (count points
// from..to inclusive), so a grid is dense where races live and sparse elsewhere:
//   {"name": "default", "description": "...", "nominal_fuel_mj": 83.83,
//    "nominal": {"fuel_mj": [60, {"from": 70, "to": 90, "count": 21}, 100],
//                "battery_delta_mj": [...], "mass_kg": [...]},
//    "battery": {"fuel_mj": [...], "battery_delta_mj": [...], "mass_kg": [...],
//                "battery_init_mj": [...]}}
// Points are numbered in a fixed order (data set, then ΔE_b, m, E_b,init, ΔE_f innermost) so
// that an index names the same point in every run and shard. A chain is a line of points that
// differ only in ΔE_f: one worker solves it in order, warm-starting each solve from the last.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace pitwall::api {

struct GridPoint {
  std::int64_t index = 0;
  bool battery_bounds = false;  // false: "nominal" data set
  double fuel_j = 0.0;
  double battery_delta_j = 0.0;
  double mass_kg = 0.0;
  double battery_init_j = 0.0;
};

// A battery-limit point whose lap cannot start and end inside the battery window (10)-(11):
// inadmissible by definition, stored as such without a solve.
inline bool inadmissible_battery_point(const GridPoint& p, double window_j) {
  const double end_j = p.battery_init_j + p.battery_delta_j;
  return p.battery_bounds && (p.battery_init_j > window_j || end_j < 0.0 || end_j > window_j);
}

struct GridChain {
  std::size_t index = 0;  // chain number, for sharding
  // Indices into MapGrid::points: a line along ΔE_f (nominal set) or along E_b,init (battery-
  // limit set), ascending.
  std::vector<std::size_t> points;
};

struct MapGrid {
  std::string name;
  nlohmann::json spec;  // the grid document as given (part of the map's inputs hash)
  std::vector<GridPoint> points;
  std::vector<GridChain> chains;
  double nominal_battery_init_j = 2e6;  // E_b,init of the nominal set (bounds off: irrelevant)
  // 100 % of ΔE_f for the track the grid is for (race fuel energy / race laps): where the
  // ripple check of the fitted map looks (95-105 %). Optional "nominal_fuel_mj"; 0 when absent.
  double nominal_fuel_j = 0.0;
};

// Parses and expands a grid document; `source` names it in errors. Every axis value is checked
// against physical limits (fuel > 0, mass > 0, E_b,init within [0, 20] MJ, ...), and an empty or
// oversized grid (more than 200 000 points) is refused.
MapGrid grid_from_json(const nlohmann::json& doc, const std::string& source);
// A built-in name (data/grids/NAME.json) or a path to a grid file.
MapGrid resolve_grid(const std::string& name_or_path, const std::string& field);

}  // namespace pitwall::api
