#include "engine/race/race_events.hpp"

#include <cmath>

#include <fmt/format.h>

#include "engine/model/error.hpp"
#include "engine/race/race_bounds.hpp"
#include "engine/race/race_feasibility.hpp"
#include "engine/race/race_limits.hpp"

namespace pitwall::engine {

using race::fmt_mj;

const LapTimeModelPtr& RaceMaps::for_kind(LapKind kind) const {
  switch (kind) {
    case LapKind::kInLap:
      return in_lap;
    case LapKind::kOutLap:
      return out_lap;
    case LapKind::kSafetyCar:
      return safety_car;
    case LapKind::kOvertake:
      return overtake;
    case LapKind::kNormal:
      break;
  }
  return normal;
}

namespace {

const char* map_field(LapKind kind) {
  switch (kind) {
    case LapKind::kInLap:
      return "maps.in_lap";
    case LapKind::kOutLap:
      return "maps.out_lap";
    case LapKind::kSafetyCar:
      return "maps.safety_car";
    case LapKind::kOvertake:
      return "maps.overtake";
    case LapKind::kNormal:
      break;
  }
  return "maps.normal";
}

std::string lap_range(int n) {
  return "1.." + std::to_string(n);
}

}  // namespace

void validate_events(const RaceSetup& s, const RaceEvents& e, const std::string& prefix) {
  std::vector<FieldProblem> out;
  if (s.laps < 1) throw InputError("laps", "the race needs at least one lap", "N >= 1");
  const int n = s.laps;
  // Who claims each lap's map (pit stops, safety cars, Overtake), for the overlap check.
  std::vector<std::string> owner(n + 2);
  // `field` names the event, `what` the claim (an in-lap's out-lap is the stop's claim too).
  auto claim = [&](int lap, const std::string& field, const std::string& what) {
    if (lap < 1 || lap > n) return;
    if (!owner[lap].empty())
      out.push_back({field, "lap " + std::to_string(lap) + " is already taken by " + owner[lap],
                     "events on distinct laps"});
    else
      owner[lap] = what;
  };
  for (std::size_t j = 0; j < e.pit_stops.size(); ++j) {
    const std::string f = prefix + event_field("pit_stops", j, "in_lap");
    const int in = e.pit_stops[j].in_lap;
    if (in < 1 || in > n - 1) {
      out.push_back({f, "in-lap " + std::to_string(in) + " does not exist or has no out-lap",
                     "1.." + std::to_string(n - 1)});
      continue;
    }
    claim(in, f, f);
    claim(in + 1, f, f + " (its out-lap)");
  }
  // A period of laps (safety car, Overtake) claims each of its laps.
  const auto periods = [&](const std::vector<LapPeriod>& list, const char* name) {
    for (std::size_t j = 0; j < list.size(); ++j) {
      const std::string f = prefix + event_field(name, j);
      const LapPeriod& sc = list[j];
      if (sc.first_lap < 1 || sc.first_lap > n) {
        out.push_back({f + ".first_lap", "lap " + std::to_string(sc.first_lap) + " does not exist",
                       lap_range(n)});
        continue;
      }
      if (sc.last_lap < sc.first_lap || sc.last_lap > n) {
        out.push_back(
            {f + ".last_lap",
             "lap " + std::to_string(sc.last_lap) + " is before the first lap or does not exist",
             std::to_string(sc.first_lap) + ".." + std::to_string(n)});
        continue;
      }
      for (int lap = sc.first_lap; lap <= sc.last_lap; ++lap) claim(lap, f, f);
    }
  };
  periods(e.safety_cars, "safety_cars");
  periods(e.overtakes, "overtakes");
  std::vector<int> forced_at(n + 1, -1);
  for (std::size_t j = 0; j < e.forced.size(); ++j) {
    const std::string f = prefix + event_field("forced", j);
    const ForcedAllocation& a = e.forced[j];
    if (a.lap < 1 || a.lap > n) {
      out.push_back({f + ".lap", "lap " + std::to_string(a.lap) + " does not exist", lap_range(n)});
      continue;
    }
    if (forced_at[a.lap] >= 0)
      out.push_back({f + ".lap",
                     "lap " + std::to_string(a.lap) + " already has a forced allocation (forced[" +
                         std::to_string(forced_at[a.lap]) + "])",
                     "one forced allocation per lap"});
    forced_at[a.lap] = static_cast<int>(j);
    if (!a.fuel_j && !a.battery_delta_j)
      out.push_back({f, "sets neither fuel_j nor battery_delta_j", "at least one"});
  }
  if (!out.empty()) throw InputError(out);

  // Maps: every kind the events need must be there.
  const std::vector<LapKind> kinds = lap_kinds(s, e);
  std::vector<bool> reported(kLapKinds, false);
  for (int i = 0; i < n; ++i) {
    const LapKind k = kinds[i];
    if (!s.maps.for_kind(k) && !reported[static_cast<int>(k)]) {
      reported[static_cast<int>(k)] = true;
      out.push_back({map_field(k),
                     std::string("no ") + lap_kind_name(k) + " map, but lap " +
                         std::to_string(i + 1) + " needs one",
                     "a map for every lap kind used"});
    }
  }
  if (!out.empty()) throw InputError(out);

  // Forced energies inside their lap's map range.
  for (std::size_t j = 0; j < e.forced.size(); ++j) {
    const ForcedAllocation& a = e.forced[j];
    const std::string f = prefix + event_field("forced", j);
    const MapRanges& r = s.maps.for_kind(kinds[a.lap - 1])->ranges();
    if (a.fuel_j && (!std::isfinite(*a.fuel_j) || *a.fuel_j < 0.0 || !r.fuel_j.contains(*a.fuel_j)))
      out.push_back({f + ".fuel_j", "fuel energy " + fmt_mj(*a.fuel_j) + " outside the map's range",
                     race::interval(fmt_mj(std::max(0.0, r.fuel_j.min)), fmt_mj(r.fuel_j.max))});
    if (a.battery_delta_j &&
        (!std::isfinite(*a.battery_delta_j) || !r.battery_delta_j.contains(*a.battery_delta_j)))
      out.push_back({f + ".battery_delta_j",
                     "battery energy " + fmt_mj(*a.battery_delta_j) + " outside the map's range",
                     race::interval(fmt_mj(r.battery_delta_j.min), fmt_mj(r.battery_delta_j.max))});
  }
  if (!out.empty()) throw InputError(out);
}

std::vector<LapKind> lap_kinds(const RaceSetup& s, const RaceEvents& e) {
  std::vector<LapKind> kinds(std::max(0, s.laps), LapKind::kNormal);
  for (const PitStop& p : e.pit_stops) {
    if (p.in_lap >= 1 && p.in_lap <= s.laps) kinds[p.in_lap - 1] = LapKind::kInLap;
    if (p.in_lap >= 1 && p.in_lap + 1 <= s.laps) kinds[p.in_lap] = LapKind::kOutLap;
  }
  const auto periods = [&](const std::vector<LapPeriod>& list, LapKind kind) {
    for (const LapPeriod& sc : list)
      for (int lap = std::max(1, sc.first_lap); lap <= std::min(s.laps, sc.last_lap); ++lap)
        kinds[lap - 1] = kind;
  };
  periods(e.safety_cars, LapKind::kSafetyCar);
  periods(e.overtakes, LapKind::kOvertake);
  return kinds;
}

namespace {

RaceProblem problem_from(const RaceSetup& s, const RaceEvents& e, int first_lap) {
  const std::vector<LapKind> kinds = lap_kinds(s, e);
  RaceProblem p;
  p.first_lap = first_lap;
  for (int lap = first_lap; lap <= s.laps; ++lap) {
    RaceLap l;
    l.kind = kinds[lap - 1];
    l.model = s.maps.for_kind(l.kind);
    p.laps.push_back(l);
  }
  for (const ForcedAllocation& a : e.forced) {
    if (a.lap < first_lap) continue;
    RaceLap& l = p.laps[a.lap - first_lap];
    l.fixed_fuel_j = a.fuel_j;
    l.fixed_battery_delta_j = a.battery_delta_j;
  }
  p.fuel_load_kg = s.fuel_load_kg;
  p.car_mass_kg = s.car_mass_kg;
  p.h_lhv_j_per_kg = s.h_lhv_j_per_kg;
  p.battery_window_j = s.battery_window_j;
  p.initial_battery_j = s.initial_battery_j;
  p.final_battery_min_j = s.final_battery_min_j;
  p.final_fuel_min_kg = s.final_fuel_min_kg;
  p.fuel_load_max_kg = s.fuel_load_max_kg;
  return p;
}

}  // namespace

RaceProblem race_problem(const RaceSetup& s, const RaceEvents& e) {
  if (!s.maps.normal) throw InputError("maps.normal", "no lap-time map for normal laps", "a map");
  validate_events(s, e);
  RaceProblem p = problem_from(s, e, 1);
  validate_race_problem(p);
  return p;
}

RaceProblem mpc_problem(const RaceSetup& s, const RaceEvents& known, const MpcMeasurement& m) {
  if (!s.maps.normal) throw InputError("maps.normal", "no lap-time map for normal laps", "a map");
  validate_events(s, known);
  std::vector<FieldProblem> out;
  if (m.lap < 1 || m.lap > s.laps)
    throw InputError("measured.lap", "lap " + std::to_string(m.lap) + " does not exist",
                     lap_range(s.laps));
  const double fuel_j = s.fuel_load_kg * s.h_lhv_j_per_kg;
  if (!std::isfinite(m.fuel_used_j) || m.fuel_used_j < 0.0 || m.fuel_used_j > fuel_j)
    out.push_back({"measured.fuel_used_j",
                   "consumed fuel energy " + fmt_mj(m.fuel_used_j) + " is not within the fuel load",
                   "[0, " + fmt_mj(fuel_j) + "]"});
  if (!std::isfinite(m.battery_j) || m.battery_j < 0.0 || m.battery_j > s.battery_window_j)
    out.push_back({"measured.battery_j",
                   "battery energy " + fmt_mj(m.battery_j) + " is outside the battery window",
                   "[0, " + fmt_mj(s.battery_window_j) + "]"});
  if (!out.empty()) throw InputError(out);
  RaceProblem p = problem_from(s, known, m.lap);
  p.initial_fuel_used_j = m.fuel_used_j;
  p.initial_battery_j = m.battery_j;
  const MapRanges& r = p.laps.front().model->ranges();
  if (!r.battery_init_j.contains(m.battery_j))
    throw InputError("measured.battery_j",
                     "battery energy " + fmt_mj(m.battery_j) + " at lap " + std::to_string(m.lap) +
                         " is outside the map's E_b,init range",
                     race::interval(fmt_mj(r.battery_init_j.min), fmt_mj(r.battery_init_j.max)));
  if (!r.mass_kg.contains(p.initial_mass_kg())) {
    // The limit is the exact range of consumed fuel with which laps k..N can still be finished
    // (finishing_fuel_load_range), not just lap k's map range.
    const FuelLoadRange finish = finishing_fuel_load_range(p);
    const double h = s.h_lhv_j_per_kg, used_kg = m.fuel_used_j / h;
    std::string limit = "car mass in " + race::interval(fmt::format("{:.5g}", r.mass_kg.min),
                                                        fmt::format("{:.5g}", r.mass_kg.max),
                                                        " kg (no fuel use finishes the race)");
    if (!finish.empty())
      limit = "fuel used in " +
              race::interval(fmt_mj(std::max(0.0, s.fuel_load_kg - (finish.max_kg - used_kg)) * h),
                             fmt_mj((s.fuel_load_kg - (finish.min_kg - used_kg)) * h));
    throw InputError("measured.fuel_used_j",
                     "car mass " + fmt::format("{:.5g}", p.initial_mass_kg()) + " kg at lap " +
                         std::to_string(m.lap) + " from the consumed fuel is outside the map's " +
                         "mass range " +
                         race::interval(fmt::format("{:.5g}", r.mass_kg.min),
                                        fmt::format("{:.5g}", r.mass_kg.max), " kg"),
                     limit);
  }
  validate_race_problem(p, "mpc.");
  return p;
}

}  // namespace pitwall::engine
