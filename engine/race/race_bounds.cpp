#include "engine/race/race_bounds.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace pitwall::engine::race {

LapBounds lap_bounds(const RaceLap& lap, double battery_window_j) {
  const MapRanges& r = lap.model->ranges();
  LapBounds b;
  b.fuel_j = {std::max(0.0, r.fuel_j.min), r.fuel_j.max};
  if (lap.fixed_fuel_j) b.fuel_j = {*lap.fixed_fuel_j, *lap.fixed_fuel_j};
  b.battery_delta_j = {r.battery_delta_j.min, r.battery_delta_j.max};
  if (lap.fixed_battery_delta_j)
    b.battery_delta_j = {*lap.fixed_battery_delta_j, *lap.fixed_battery_delta_j};
  b.mass_kg = {r.mass_kg.min, r.mass_kg.max};
  b.battery_j = {std::max(0.0, r.battery_init_j.min),
                 std::min(battery_window_j, r.battery_init_j.max)};
  return b;
}

std::string fmt_mj(double j) {
  return fmt::format("{:.5g}", j / 1e6) + " MJ";
}
std::string fmt_kg(double kg) {
  return fmt::format("{:.5g}", kg) + " kg";
}

std::string interval(const std::string& lo, const std::string& hi, const std::string& suffix) {
  std::string s = "[";
  s += lo;
  s += ", ";
  s += hi;
  s += "]";
  s += suffix;
  return s;
}

}  // namespace pitwall::engine::race
