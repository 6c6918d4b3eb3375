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
// any) as a numerical failure, the others optimal with the synthetic surface's lap time and
// slopes.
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
      const engine::MapInput at{g.fuel_j, g.battery_delta_j, g.mass_kg, g.battery_init_j};
      r.lap_time_s = surface.lap_time_s(at);
      // Sensitivities as a build stores them: here central differences of the surface.
      auto slope = [&](double engine::MapInput::*input, double h) {
        auto hi = at, lo = at;
        hi.*input += h;
        lo.*input -= h;
        return (surface.lap_time_s(hi) - surface.lap_time_s(lo)) / (2.0 * h);
      };
      r.dt_dfuel_s_per_j = slope(&engine::MapInput::fuel_j, 1e3);
      r.dt_dbattery_s_per_j = slope(&engine::MapInput::battery_delta_j, 1e3);
      r.dt_dmass_s_per_kg = slope(&engine::MapInput::mass_kg, 1e-3);
    }
    store.put(r);
  }
}

}  // namespace pitwall::map_test
