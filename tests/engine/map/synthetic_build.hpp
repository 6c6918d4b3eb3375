#pragma once
// A build database of synthetic lap times for a real map's grid, stored as `map build` stores
// its points, so that api::fit_map makes a genuine map artifact from it in a second.
#include <string>

#include "api/map_build.hpp"
#include "api/map_grid.hpp"
#include "engine/map/synthetic.hpp"
#include "storage/map_build_store.hpp"

namespace pitwall::map_test {

// Every grid point of `in` into the build database at `db_path` (recorded with `record`, the
// build's record): points outside the battery window as inadmissible, point `failed_index` (if
// any) as a numerical failure, the others optimal with the synthetic surface's lap time.
inline void store_synthetic_points(const api::ResolvedMapInputs& in, const std::string& db_path,
                                   const std::string& record, int failed_index = -1) {
  engine::SyntheticSurface surface;
  surface.nominal_fuel_j = 83.83e6;
  const double window = in.setup.rules.battery_window_j;
  storage::MapBuildStore store(db_path, in.id, record);
  for (const auto& g : in.grid.points) {
    storage::MapPointRecord r;
    r.index = g.index;
    r.dataset = g.battery_bounds ? "battery" : "nominal";
    r.fuel_j = g.fuel_j;
    r.battery_delta_j = g.battery_delta_j;
    r.mass_kg = g.mass_kg;
    r.battery_init_j = g.battery_init_j;
    if (api::inadmissible_battery_point(g, window)) {
      r.status = "inadmissible";
    } else if (g.index == failed_index) {
      r.status = "numerical_failure";
    } else {
      r.status = "optimal";
      r.lap_time_s = surface.lap_time_s({g.fuel_j, g.battery_delta_j, g.mass_kg, g.battery_init_j});
    }
    store.put(r);
  }
}

}  // namespace pitwall::map_test
