// validate_race_problem: bad input is an InputError naming the field and the limit.
#include <fmt/format.h>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "engine/model/car.hpp"
#include "engine/model/error.hpp"
#include "engine/model/regulations.hpp"
#include "engine/race/race_bounds.hpp"
#include "engine/race/race_feasibility.hpp"
#include "engine/race/race_problem.hpp"

namespace pitwall::engine {

const char* lap_kind_name(LapKind kind) {
  switch (kind) {
    case LapKind::kNormal:
      return "normal";
    case LapKind::kInLap:
      return "in_lap";
    case LapKind::kOutLap:
      return "out_lap";
    case LapKind::kSafetyCar:
      return "safety_car";
    case LapKind::kOvertake:
      return "overtake";
  }
  return "normal";
}

namespace {

using race::fmt_kg;
using race::fmt_mj;

bool finite(double v) {
  return std::isfinite(v);
}

std::string range_text(const InputRange& r, double scale, const char* unit) {
  std::string s = "[";  // (not "[" + std::string: GCC 12 -Wrestrict false positive)
  s += fmt::format("{:.5g}", r.min / scale);
  s += ", ";
  s += fmt::format("{:.5g}", r.max / scale);
  s += "] ";
  s += unit;
  return s;
}

}  // namespace

void validate_race_problem(const RaceProblem& p, const std::string& prefix, bool check_fuel_load) {
  std::vector<FieldProblem> out;
  auto add = [&](const std::string& field, std::string message, std::string limit = {}) {
    out.push_back({prefix + field, std::move(message), std::move(limit)});
  };

  if (p.laps.empty()) add("laps", "the race needs at least one lap", "N >= 1");
  if (p.first_lap < 1) add("first_lap", "lap numbers start at 1", ">= 1");
  // The car's and the rules' values, by their own limits (engine/model/car.hpp, regulations.hpp).
  const auto own_limit = [&](const FieldLimit& limit, double value, const char* field) {
    const FieldNamer namer = [&](const std::string&) -> std::optional<FieldName> {
      return FieldName{prefix + field, field, 1.0};
    };
    if (auto problem = limit_problem(limit, value, namer, field)) out.push_back(*problem);
  };
  own_limit(limit_named(car_limit_table(), "mass_car_kg"), p.car_mass_kg, "car_mass_kg");
  own_limit(limit_named(car_limit_table(), "h_lhv_j_per_kg"), p.h_lhv_j_per_kg, "h_lhv_j_per_kg");
  own_limit(limit_named(regulations_limit_table(), "battery_window_j"), p.battery_window_j,
            "battery_window_j");
  if (!finite(p.fuel_load_kg) || p.fuel_load_kg < 0.0)
    add("fuel_load_kg", "must be a non-negative mass, got " + fmt::format("{:.5g}", p.fuel_load_kg),
        ">= 0 kg");
  else if (p.fuel_load_kg > p.fuel_load_max_kg)
    add("fuel_load_kg", fmt_kg(p.fuel_load_kg) + " exceeds the tank capacity / fuel allowance",
        "<= " + fmt_kg(p.fuel_load_max_kg));
  if (!out.empty()) throw InputError(out);  // the rest needs these

  const double fuel_j = p.fuel_load_kg * p.h_lhv_j_per_kg;
  if (!finite(p.initial_fuel_used_j) || p.initial_fuel_used_j < 0.0 ||
      p.initial_fuel_used_j > fuel_j * (1.0 + 1e-12))
    add("initial_fuel_used_j",
        "fuel energy used before the first lap " + fmt_mj(p.initial_fuel_used_j) +
            " is not within the fuel load's energy",
        "[0, " + fmt_mj(fuel_j) + "]");
  const double e_b0 = p.initial_battery_or_full_j();
  if (!finite(e_b0) || e_b0 < 0.0 || e_b0 > p.battery_window_j)
    add("initial_battery_j", "battery energy " + fmt_mj(e_b0) + " is outside the battery window",
        "[0, " + fmt_mj(p.battery_window_j) + "]");
  if (!finite(p.final_battery_min_j) || p.final_battery_min_j > p.battery_window_j)
    add("final_battery_min_j",
        "required final battery energy " + fmt_mj(p.final_battery_min_j) +
            " is above the battery window",
        "<= " + fmt_mj(p.battery_window_j));
  if (!finite(p.final_fuel_min_kg) || p.final_fuel_min_kg < 0.0 ||
      p.final_fuel_min_kg > p.fuel_load_kg)
    add("final_fuel_min_kg",
        "required fuel left " + fmt_kg(p.final_fuel_min_kg) + " is not within the fuel load",
        "[0, " + fmt_kg(p.fuel_load_kg) + "]");

  for (std::size_t i = 0; i < p.laps.size(); ++i) {
    const RaceLap& lap = p.laps[i];
    const std::string f = "laps[" + std::to_string(i) + "]";
    const std::string which = "lap " + std::to_string(p.first_lap + static_cast<int>(i)) + " (" +
                              lap_kind_name(lap.kind) + ")";
    if (!lap.model) {
      add(f + ".model", "no lap-time map for " + which, "a map for every lap");
      continue;
    }
    const int nom = lap.model->nominal_pieces();
    const int corr = lap.model->correction_pieces();
    if (nom < 1 || nom > kMaxLapPieces || corr < 0 || corr > kMaxLapPieces) {
      add(f + ".model",
          "the map of " + which + " has " + std::to_string(nom) + " nominal and " +
              std::to_string(corr) + " correction pieces",
          "1.." + std::to_string(kMaxLapPieces) + " and 0.." + std::to_string(kMaxLapPieces));
      continue;
    }
    const MapRanges& r = lap.model->ranges();
    if (lap.fixed_fuel_j && (!finite(*lap.fixed_fuel_j) || *lap.fixed_fuel_j < 0.0 ||
                             !r.fuel_j.contains(*lap.fixed_fuel_j)))
      add(f + ".fixed_fuel_j",
          "forced fuel allocation " + fmt_mj(*lap.fixed_fuel_j) + " of " + which +
              " is outside its map's fuel range",
          range_text(r.fuel_j, 1e6, "MJ"));
    if (lap.fixed_battery_delta_j && (!finite(*lap.fixed_battery_delta_j) ||
                                      !r.battery_delta_j.contains(*lap.fixed_battery_delta_j)))
      add(f + ".fixed_battery_delta_j",
          "forced battery allocation " + fmt_mj(*lap.fixed_battery_delta_j) + " of " + which +
              " is outside its map's battery range",
          range_text(r.battery_delta_j, 1e6, "MJ"));
  }
  if (!out.empty()) throw InputError(out);

  // The first lap's inputs are fixed by the problem: they must lie in its map's data. A fuel
  // load outside the map's mass range is named with the exact range of fuel loads that finish
  // (finishing_fuel_load_range), not just the first map's range.
  const MapRanges& r0 = p.laps.front().model->ranges();
  const double m0 = p.initial_mass_kg();
  if (check_fuel_load && !r0.mass_kg.contains(m0)) {
    const double used_kg = p.initial_fuel_used_j / p.h_lhv_j_per_kg;
    const FuelLoadRange finish = finishing_fuel_load_range(p);
    const bool light = m0 < r0.mass_kg.min;
    std::string message = "car mass " + fmt_kg(p.car_mass_kg) + " + fuel " +
                          fmt_kg(p.fuel_load_kg - used_kg) + " = " + fmt_kg(m0) + " at lap " +
                          std::to_string(p.first_lap) + " is outside the map's mass range " +
                          range_text(r0.mass_kg, 1.0, "kg");
    std::string limit;
    if (finish.empty()) {
      message += "; no fuel load finishes the race on these maps";
      limit = "fuel load in [" + fmt::format("{:.5g}", r0.mass_kg.min - p.car_mass_kg + used_kg) +
              ", " + fmt::format("{:.5g}", r0.mass_kg.max - p.car_mass_kg + used_kg) +
              "] kg (no fuel load finishes)";
    } else if (light) {
      message += ": the fuel load is too small to finish (" + explain_minimum_fuel_load(p, finish) +
                 "); the least fuel load that finishes is " + fmt_kg(finish.min_kg) +
                 above_tank(p, finish.min_kg);
      limit = ">= " + fmt_kg(finish.min_kg);
    } else {
      message += "; the largest fuel load that finishes is " + fmt_kg(finish.max_kg);
      limit = "<= " + fmt_kg(finish.max_kg);
    }
    add("fuel_load_kg", message, limit);
  }
  if (!r0.battery_init_j.contains(e_b0))
    add("initial_battery_j",
        "battery energy " + fmt_mj(e_b0) + " at lap " + std::to_string(p.first_lap) +
            " is outside the map's E_b,init range",
        range_text(r0.battery_init_j, 1e6, "MJ"));
  if (!out.empty()) throw InputError(out);
}

}  // namespace pitwall::engine
