#include "api/request_limits.hpp"

#include <cmath>

#include "engine/lap/lap_limits.hpp"
#include "engine/map/adaptive_sampling.hpp"
#include "engine/map/grid_limits.hpp"
#include "engine/model/track_sampling.hpp"
#include "engine/race/race_limits.hpp"

namespace pitwall::api {
namespace {

using nlohmann::json;

constexpr double kMjPerJ = 1e-6;

template <class T>
LimitedMember member(const char* pointer, const std::vector<engine::LimitRow<T>>& table,
                     const char* field, double scale = 1.0) {
  return {pointer, engine::limit_named(table, field), scale};
}

}  // namespace

std::map<std::string, std::vector<LimitedMember>> request_limited_members() {
  const auto& step = engine::track_sampling_limit_table();
  const auto& lap = engine::lap_inputs_limit_table();
  const auto& budget = engine::solve_budget_limit_table();
  const auto& setup = engine::race_setup_limit_table();
  const auto& sweep = engine::fuel_sweep_limit_table();
  const auto& measured = engine::mpc_measurement_limit_table();
  const auto& pit = engine::pit_stop_limit_table();
  const auto& sc = engine::safety_car_limit_table();
  const auto& forced = engine::forced_allocation_limit_table();
  const auto& grid_range = engine::grid_axis_range_limit_table();
  const auto& adaptive = engine::adaptive_options_limit_table();
  return {
      // time_limit_s of a lap is bounded in openapi.yaml by the server's configured maximum
      // (--lap-time-limit-max-s), below the engine's.
      {"LapRequest",
       {member("/step_m", step, "step_m"), member("/fuel_mj", lap, "fuel_j", kMjPerJ),
        member("/battery_mj", lap, "battery_delta_j", kMjPerJ), member("/mass_kg", lap, "mass_kg"),
        member("/battery_init_mj", lap, "battery_init_j", kMjPerJ), member("/laps", setup, "laps"),
        member("/compare/fuel_mj", lap, "fuel_j", kMjPerJ),
        member("/compare/battery_mj", lap, "battery_delta_j", kMjPerJ),
        member("/compare/mass_kg", lap, "mass_kg")}},
      {"MapRequest",
       {member("/step_m", step, "step_m"),
        member("/adaptive/target_rmse_s", adaptive, "target_rmse_s"),
        member("/adaptive/max_solves", adaptive, "max_solves")}},
      {"MapEvalRequest",
       {member("/points/*/fuel_mj", lap, "fuel_j", kMjPerJ),
        member("/points/*/battery_mj", lap, "battery_delta_j", kMjPerJ),
        member("/points/*/mass_kg", lap, "mass_kg"),
        member("/points/*/battery_init_mj", lap, "battery_init_j", kMjPerJ)}},
      {"CarFitRequest",
       {member("/step_m", step, "step_m"), member("/time_limit_s", budget, "time_limit_s"),
        member("/laps/*/mass_kg", lap, "mass_kg"),
        member("/laps/*/battery_mj", lap, "battery_delta_j", kMjPerJ),
        member("/laps/*/battery_init_mj", lap, "battery_init_j", kMjPerJ)}},
      // The race definition of plans, sweeps and MPC sessions (allOf RaceBase).
      {"RaceBase",
       {member("/step_m", step, "step_m"), member("/laps", setup, "laps"),
        member("/fuel_kg", setup, "fuel_load_kg"),
        member("/battery_init_mj", setup, "initial_battery_j", kMjPerJ),
        member("/final_battery_min_mj", setup, "final_battery_min_j", kMjPerJ),
        member("/final_fuel_min_kg", setup, "final_fuel_min_kg")}},
      {"PitLaps", {member("/*", pit, "in_lap")}},
      {"SweepRequest",
       {member("/from_kg", sweep, "fuel_min_kg"), member("/to_kg", sweep, "fuel_max_kg"),
        member("/points", sweep, "points"),
        member("/refine_tolerance_kg", sweep, "refine_tolerance_kg")}},
      {"MpcLapRequest",
       {member("/lap", measured, "lap"), member("/fuel_mj", measured, "fuel_used_j", kMjPerJ),
        member("/battery_mj", measured, "battery_j", kMjPerJ)}},
      {"RaceEvents",
       {member("/pit_stops/*/in_lap", pit, "in_lap"),
        member("/safety_cars/*/first_lap", sc, "first_lap"),
        member("/safety_cars/*/last_lap", sc, "last_lap"),
        member("/overtakes/*/first_lap", sc, "first_lap"),
        member("/overtakes/*/last_lap", sc, "last_lap"), member("/forced/*/lap", forced, "lap"),
        member("/forced/*/fuel_mj", forced, "fuel_j", kMjPerJ),
        member("/forced/*/battery_mj", forced, "battery_delta_j", kMjPerJ)}},
      // An axis of an inline map grid: its ranges {from, to, count}.
      {"GridAxis", {member("/*/count", grid_range, "count")}},
  };
}

json input_limits_json() {
  const auto rows = [](const std::vector<LimitedMember>& members) {
    json out = json::array();
    for (const auto& m : members) {
      const auto bound = [&](double x) { return std::isfinite(x) ? json(x * m.scale) : json(); };
      out.push_back({{"pointer", m.pointer},
                     {"field", m.limit.name},
                     {"si_unit", m.limit.unit},
                     {"scale", m.scale},
                     {"min", bound(m.limit.min)},
                     {"max", bound(m.limit.max)},
                     {"min_inclusive", m.limit.min_inclusive},
                     {"max_inclusive", m.limit.max_inclusive},
                     {"null_is_unlimited", m.limit.unlimited_ok},
                     {"why", m.limit.why}});
    }
    return out;
  };
  json out = {{"Car", rows(car_limited_members())},
              {"Regulations", rows(regulations_limited_members())}};
  for (const auto& [schema, members] : request_limited_members()) out[schema] = rows(members);
  return out;
}

engine::FieldNamer member_namer(const std::string& field, const std::string& name, double scale) {
  return [field, name, scale](const std::string&) {
    return std::optional<engine::FieldName>(engine::FieldName{field, name, scale});
  };
}

}  // namespace pitwall::api
