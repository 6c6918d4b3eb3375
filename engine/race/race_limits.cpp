#include "engine/race/race_limits.hpp"

namespace pitwall::engine {
namespace {

// A lap number of a race: N of the longest race on the shortest track, with room to spare.
constexpr FieldLimit lap_number(const char* name) {
  return {name, "1", 1.0, kRaceLapsMax, true, true, false, "a lap of a race of at most 200 laps"};
}

}  // namespace

const std::vector<LimitRow<RaceSetup>>& race_setup_limit_table() {
  static const std::vector<LimitRow<RaceSetup>> table = {
      {{"laps", "1", 1.0, kRaceLapsMax, true, true, false, "N: a race of at most 200 laps"},
       [](const RaceSetup& s) { return static_cast<double>(s.laps); }},
      {{"fuel_load_kg", "kg", 0.0, 1000.0, true, true, false,
        "m_f (13); the tank and the allowance bound it further"},
       [](const RaceSetup& s) { return s.fuel_load_kg; }},
      {{"initial_battery_j", "J", 0.0, 1e9, true, true, false,
        "E_b at the start (8); the battery window bounds it further"},
       [](const RaceSetup& s) { return *s.initial_battery_j; },
       [](const RaceSetup& s) { return s.initial_battery_j.has_value(); }},
      {{"final_battery_min_j", "J", 0.0, 1e9, true, true, false,
        "the least E_b at the flag (9); the battery window bounds it further"},
       [](const RaceSetup& s) { return s.final_battery_min_j; }},
      {{"final_fuel_min_kg", "kg", 0.0, 1000.0, true, true, false,
        "the fuel reserve at the flag (6); the fuel load bounds it further"},
       [](const RaceSetup& s) { return s.final_fuel_min_kg; }},
  };
  return table;
}

const std::vector<LimitRow<PitStop>>& pit_stop_limit_table() {
  static const std::vector<LimitRow<PitStop>> table = {
      {lap_number("in_lap"), [](const PitStop& p) { return static_cast<double>(p.in_lap); }},
  };
  return table;
}

const std::vector<LimitRow<SafetyCar>>& safety_car_limit_table() {
  static const std::vector<LimitRow<SafetyCar>> table = {
      {lap_number("first_lap"),
       [](const SafetyCar& s) { return static_cast<double>(s.first_lap); }},
      {lap_number("last_lap"), [](const SafetyCar& s) { return static_cast<double>(s.last_lap); }},
  };
  return table;
}

const std::vector<LimitRow<ForcedAllocation>>& forced_allocation_limit_table() {
  static const std::vector<LimitRow<ForcedAllocation>> table = {
      {lap_number("lap"), [](const ForcedAllocation& a) { return static_cast<double>(a.lap); }},
      {{"fuel_j", "J", 0.0, 1e9, true, true, false,
        "a lap's fuel energy; its map's range bounds it further"},
       [](const ForcedAllocation& a) { return *a.fuel_j; },
       [](const ForcedAllocation& a) { return a.fuel_j.has_value(); }},
      {{"battery_delta_j", "J", -1e9, 1e9, true, true, false,
        "a lap's store energy change; its map's range bounds it further"},
       [](const ForcedAllocation& a) { return *a.battery_delta_j; },
       [](const ForcedAllocation& a) { return a.battery_delta_j.has_value(); }},
  };
  return table;
}

const std::vector<LimitRow<MpcMeasurement>>& mpc_measurement_limit_table() {
  static const std::vector<LimitRow<MpcMeasurement>> table = {
      {lap_number("lap"), [](const MpcMeasurement& m) { return static_cast<double>(m.lap); }},
      {{"fuel_used_j", "J", 0.0, 1e11, true, true, false,
        "fuel energy used since the start; the fuel load bounds it further"},
       [](const MpcMeasurement& m) { return m.fuel_used_j; }},
      {{"battery_j", "J", -1e9, 1e9, true, true, false,
        "the store's energy now; the battery window bounds it further"},
       [](const MpcMeasurement& m) { return m.battery_j; }},
  };
  return table;
}

const std::vector<LimitRow<FuelSweepOptions>>& fuel_sweep_limit_table() {
  static const std::vector<LimitRow<FuelSweepOptions>> table = {
      {{"fuel_min_kg", "kg", 0.0, 1000.0, true, true, false,
        "a fuel load; the tank and the allowance bound it further"},
       [](const FuelSweepOptions& o) { return o.fuel_min_kg; }},
      {{"fuel_max_kg", "kg", 0.0, 1000.0, true, true, false,
        "a fuel load; the tank and the allowance bound it further"},
       [](const FuelSweepOptions& o) { return o.fuel_max_kg; }},
      {{"points", "1", 2.0, kSweepPointsMax, true, true, false,
        "both ends of the range, and one solve per point"},
       [](const FuelSweepOptions& o) { return static_cast<double>(o.points); }},
      {{"refine_tolerance_kg", "kg", 0.001, 10.0, true, true, false,
        "the golden-section bracket's final width: below a gram is noise"},
       [](const FuelSweepOptions& o) { return o.refine_tolerance_kg; }},
  };
  return table;
}

std::string event_field(const char* list, std::size_t j, const char* member) {
  std::string s = list;
  s += '[';
  s += std::to_string(j);
  s += ']';
  if (member[0] != '\0') {
    s += '.';
    s += member;
  }
  return s;
}

std::vector<FieldProblem> RaceSetup::problems(const FieldNamer& namer) const {
  std::vector<FieldProblem> out;
  apply_limits(race_setup_limit_table(), *this, namer, "", out);
  return out;
}

std::vector<FieldProblem> RaceEvents::problems(const FieldNamer& namer) const {
  std::vector<FieldProblem> out;
  for (std::size_t j = 0; j < pit_stops.size(); ++j)
    apply_limits(pit_stop_limit_table(), pit_stops[j], namer, event_field("pit_stops", j) + ".",
                 out);
  for (std::size_t j = 0; j < safety_cars.size(); ++j)
    apply_limits(safety_car_limit_table(), safety_cars[j], namer,
                 event_field("safety_cars", j) + ".", out);
  for (std::size_t j = 0; j < overtakes.size(); ++j)
    apply_limits(safety_car_limit_table(), overtakes[j], namer, event_field("overtakes", j) + ".",
                 out);
  for (std::size_t j = 0; j < forced.size(); ++j)
    apply_limits(forced_allocation_limit_table(), forced[j], namer, event_field("forced", j) + ".",
                 out);
  return out;
}

std::vector<FieldProblem> MpcMeasurement::problems(const FieldNamer& namer) const {
  std::vector<FieldProblem> out;
  apply_limits(mpc_measurement_limit_table(), *this, namer, "", out);
  return out;
}

std::vector<FieldProblem> FuelSweepOptions::problems(const FieldNamer& namer) const {
  std::vector<FieldProblem> out;
  apply_limits(fuel_sweep_limit_table(), *this, namer, "", out);
  return out;
}

}  // namespace pitwall::engine
