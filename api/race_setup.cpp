#include "api/race_setup.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "api/car_io.hpp"
#include "api/lap_use_case.hpp"
#include "api/race_maps.hpp"
#include "api/track_io.hpp"
#include "engine/model/track_sampling.hpp"
#include "engine/race/lap_time_model.hpp"
#include "engine/race/race_limits.hpp"

namespace pitwall::api {
namespace {

using engine::FieldProblem;
using engine::InputError;
using engine::LapKind;
using nlohmann::json;

std::string kg(double x) {
  return fmt::format("{:.4g}", x) + " kg";
}

std::string mj(double x) {
  return fmt::format("{:.4g}", x) + " MJ";
}

bool starts_with(const std::string& s, const std::string& p) {
  return s.rfind(p, 0) == 0;
}

}  // namespace

const RaceMap* ResolvedRace::map_of(LapKind kind) const {
  for (const auto& m : maps)
    if (m.kind == kind) return &m;
  return nullptr;
}

int race_laps(const RaceBase& base, std::vector<std::string>* notes) {
  const RaceFields& f = base.fields;
  int laps = 0;
  if (base.laps) {
    laps = *base.laps;
  } else if (const auto known = track_race_laps(base.track, f.track)) {
    laps = *known;
    if (notes)
      notes->push_back("laps: " + std::to_string(laps) + " (the race distance of " + base.track +
                       ")");
  } else {
    throw InputError(
        f.laps, "track '" + base.track + "' has no known race distance: give the laps",
        engine::limit_text(engine::limit_named(engine::race_setup_limit_table(), "laps"), "laps"));
  }
  // The ranges are the track sampling's and the race setup's (engine/model/track_sampling.hpp,
  // engine/race/race_limits.hpp), for flags and bodies alike.
  const engine::FieldNamer namer =
      [&](const std::string& field) -> std::optional<engine::FieldName> {
    if (field == "step_m") return engine::FieldName{f.step_m, "step_m", 1.0};
    if (field == "laps") return engine::FieldName{f.laps, "laps", 1.0};
    return std::nullopt;
  };
  std::vector<FieldProblem> problems = engine::TrackSampling{base.step_m}.problems(namer);
  engine::RaceSetup setup;
  setup.laps = laps;
  for (auto& p : setup.problems(namer)) problems.push_back(std::move(p));
  if (!problems.empty()) throw InputError(problems);
  return laps;
}

ResolvedRace resolve_race(const RaceBase& base, const std::set<LapKind>& kinds,
                          const std::map<LapKind, std::string>& why) {
  const RaceFields& f = base.fields;
  ResolvedRace r;
  const int laps = race_laps(base, &r.notes);
  r.car = resolve_car(base.car, f.car);
  r.rules = resolve_regulations(base.regulations, f.regulations);
  check_car_against_regulations(r.car, base.car, r.rules, base.regulations);

  // Fuel load: at most the tank and the race allowance (6), (13).
  const NominalLap nominal = nominal_lap(r.car, r.rules, laps);
  r.fuel_load_max_kg = nominal.race_fuel_kg;
  r.fuel_load_max_source = engine::race_fuel_source_name(nominal.race_fuel_source);
  const double fuel_kg = base.fuel_kg.value_or(r.fuel_load_max_kg);
  r.fuel_load_source = base.fuel_kg ? "requested" : r.fuel_load_max_source;
  if (!std::isfinite(fuel_kg) || fuel_kg < 0.0) {
    throw InputError(f.fuel_kg,
                     "must be a non-negative fuel mass, got " + fmt::format("{:.6g}", fuel_kg),
                     ">= 0 kg");
  }
  if (fuel_kg > r.fuel_load_max_kg) {
    throw InputError(f.fuel_kg,
                     kg(fuel_kg) + " is more than the " + r.fuel_load_max_source + " of " +
                         base.car + " under " + base.regulations,
                     "<= " + kg(r.fuel_load_max_kg));
  }
  const double window_mj = r.rules.battery_window_j / 1e6;
  if (base.battery_init_mj && (!std::isfinite(*base.battery_init_mj) ||
                               *base.battery_init_mj < 0.0 || *base.battery_init_mj > window_mj)) {
    throw InputError(f.battery_init_mj,
                     "battery energy " + fmt::format("{:.6g}", *base.battery_init_mj) +
                         " MJ at the start is outside the battery window",
                     "0 <= E_b <= " + mj(window_mj));
  }
  if (!std::isfinite(base.final_battery_min_mj) || base.final_battery_min_mj > window_mj) {
    throw InputError(f.final_battery_min_mj, "is above the battery window", "<= " + mj(window_mj));
  }
  if (!std::isfinite(base.final_fuel_min_kg) || base.final_fuel_min_kg < 0.0 ||
      base.final_fuel_min_kg > fuel_kg) {
    throw InputError(f.final_fuel_min_kg, "the fuel reserve must be within the fuel load",
                     "0 <= reserve <= " + kg(fuel_kg));
  }

  // Maps: normal always, the others when the race needs them.
  std::set<LapKind> wanted = kinds;
  wanted.insert(LapKind::kNormal);
  std::vector<FieldProblem> problems;
  std::map<double, std::string> track_hashes;
  for (const LapKind kind : {LapKind::kNormal, LapKind::kInLap, LapKind::kOutLap,
                             LapKind::kSafetyCar, LapKind::kOvertake}) {
    if (!wanted.count(kind)) continue;
    RaceMap m;
    m.kind = kind;
    const auto w = why.find(kind);
    try {
      m.stored = find_race_map(base, kind, w == why.end() ? std::string() : w->second, m.how);
      check_provenance(m.stored, kind, base, r.car, r.rules, track_hashes, problems);
      m.model = engine::make_map_model(m.stored.document.map);
    } catch (const InputError& e) {
      // Each map's lookup resolves the track, car and rules again: one problem of theirs (an
      // unknown --track) is said once, not once per map.
      for (const auto& p : e.problems()) {
        const bool said = std::any_of(problems.begin(), problems.end(), [&](const auto& q) {
          return q.field == p.field && q.message == p.message && q.limit == p.limit;
        });
        if (!said) problems.push_back(p);
      }
      continue;
    }
    r.maps.push_back(std::move(m));
  }
  if (!problems.empty()) throw InputError(problems);

  // The first lap's map must cover the car at the start: m = m_car + m_f (13). Above its mass
  // range is bad input here; below it the engine names the exact least fuel load that finishes
  // (which depends on the events' laps and maps, not known here).
  const RaceMap& normal = *r.map_of(LapKind::kNormal);
  const auto& ranges = normal.model->ranges();
  const double m0 = r.car.mass_car_kg + fuel_kg;
  if (m0 > ranges.mass_kg.max && !ranges.mass_kg.contains(m0)) {
    const double lo = std::max(0.0, ranges.mass_kg.min - r.car.mass_car_kg);
    const double hi = std::min(r.fuel_load_max_kg, ranges.mass_kg.max - r.car.mass_car_kg);
    throw InputError(f.fuel_kg,
                     "car " + kg(r.car.mass_car_kg) + " + fuel " + kg(fuel_kg) + " = " + kg(m0) +
                         " is outside the map's mass range [" +
                         fmt::format("{:.6g}", ranges.mass_kg.min) + ", " +
                         fmt::format("{:.6g}", ranges.mass_kg.max) + "] kg",
                     lo <= hi ? "fuel load in [" + fmt::format("{:.4g}", lo) + ", " +
                                    fmt::format("{:.4g}", hi) + "] kg"
                              : "no fuel load fits this map");
  }
  const double e_b0_j =
      base.battery_init_mj ? *base.battery_init_mj * 1e6 : r.rules.battery_window_j;
  if (!ranges.battery_init_j.contains(e_b0_j)) {
    throw InputError(
        f.battery_init_mj,
        "battery energy " + mj(e_b0_j / 1e6) + " at the start is outside the map's E_b,init range",
        "[" + fmt::format("{:.6g}", ranges.battery_init_j.min / 1e6) + ", " +
            fmt::format("{:.6g}", ranges.battery_init_j.max / 1e6) + "] MJ");
  }

  engine::RaceSetup& s = r.setup;
  s.laps = laps;
  for (const auto& m : r.maps) {
    switch (m.kind) {
      case LapKind::kNormal:
        s.maps.normal = m.model;
        break;
      case LapKind::kInLap:
        s.maps.in_lap = m.model;
        break;
      case LapKind::kOutLap:
        s.maps.out_lap = m.model;
        break;
      case LapKind::kSafetyCar:
        s.maps.safety_car = m.model;
        break;
      case LapKind::kOvertake:
        s.maps.overtake = m.model;
        break;
    }
  }
  s.fuel_load_kg = fuel_kg;
  s.car_mass_kg = r.car.mass_car_kg;
  s.h_lhv_j_per_kg = r.car.h_lhv_j_per_kg;
  s.battery_window_j = r.rules.battery_window_j;
  if (base.battery_init_mj) s.initial_battery_j = *base.battery_init_mj * 1e6;
  s.final_battery_min_j = base.final_battery_min_mj * 1e6;
  s.final_fuel_min_kg = base.final_fuel_min_kg;
  s.fuel_load_max_kg = r.fuel_load_max_kg;

  json maps = json::object();
  for (const auto& m : r.maps) {
    maps[engine::lap_kind_name(m.kind)] = {{"map_id", m.stored.id},
                                           {"file", m.stored.path.string()},
                                           {"variant", map_variant_of(m.kind)},
                                           {"found_by", m.how}};
  }
  r.header = {{"track", base.track},
              {"car", base.car},
              {"regulations", base.regulations},
              {"laps", laps},
              {"fuel_load_kg", fuel_kg},
              {"fuel_load_source", r.fuel_load_source},
              {"fuel_load_max_kg", r.fuel_load_max_kg},
              {"car_mass_kg", r.car.mass_car_kg},
              {"h_lhv_mj_per_kg", r.car.h_lhv_j_per_kg / 1e6},
              {"battery_window_mj", window_mj},
              {"battery_init_mj", e_b0_j / 1e6},
              {"final_battery_min_mj", base.final_battery_min_mj},
              {"final_fuel_min_kg", base.final_fuel_min_kg},
              {"maps", maps}};
  r.base = base;
  return r;
}

engine::LapProblem lap_setup_for(const ResolvedRace& race, LapKind kind) {
  const RaceMap* m = race.map_of(kind);
  const std::string& field = map_field_of(race.base.fields, kind);
  if (m == nullptr) throw InputError(field, "no map of this lap kind was resolved");
  if (kind == LapKind::kSafetyCar) {
    throw InputError(field, "the lap solver has no safety-car variant to post-evaluate with",
                     "normal, in-lap and out-lap laps");
  }
  double step_m = race.base.step_m;
  const json& prov = m->stored.document.provenance;
  if (prov.contains("step_m") && prov["step_m"].is_number()) step_m = prov["step_m"].get<double>();
  engine::LapProblem p;
  p.track = resolve_track(race.base.track, step_m, race.base.fields.track);
  p.car = race.car;
  p.rules = race.rules;
  p.variant.battery_path_bounds = true;
  p.variant.pit = kind == LapKind::kInLap    ? engine::PitVariant::kInLap
                  : kind == LapKind::kOutLap ? engine::PitVariant::kOutLap
                                             : engine::PitVariant::kNone;
  p.overtake = kind == LapKind::kOvertake;
  return p;
}

InputError translate_race_error(const InputError& e, const RaceFields& f) {
  std::vector<FieldProblem> out;
  static const std::map<std::string, std::string RaceFields::*> exact = {
      {"laps", &RaceFields::laps},
      {"fuel_load_kg", &RaceFields::fuel_kg},
      {"initial_battery_j", &RaceFields::battery_init_mj},
      {"final_battery_min_j", &RaceFields::final_battery_min_mj},
      {"final_fuel_min_kg", &RaceFields::final_fuel_min_kg},
      {"maps.normal", &RaceFields::map},
      {"maps.in_lap", &RaceFields::in_lap_map},
      {"maps.out_lap", &RaceFields::out_lap_map},
      {"maps.safety_car", &RaceFields::safety_car_map},
      {"maps.overtake", &RaceFields::overtake_map},
      {"measured.lap", &RaceFields::lap},
      {"measured.fuel_used_j", &RaceFields::fuel_used_mj},
      {"measured.battery_j", &RaceFields::battery_mj},
      {"mpc.initial_fuel_used_j", &RaceFields::fuel_used_mj},
      {"mpc.initial_battery_j", &RaceFields::battery_mj},
      {"mpc.fuel_load_kg", &RaceFields::fuel_kg},
      {"sweep.fuel_min_kg", &RaceFields::from_kg},
      {"sweep.fuel_max_kg", &RaceFields::to_kg},
      {"sweep.points", &RaceFields::points},
  };
  for (FieldProblem p : e.problems()) {
    if (const auto it = exact.find(p.field); it != exact.end()) {
      p.field = f.*(it->second);
    } else if (starts_with(p.field, "events.")) {
      if (auto m = f.events.member_of(p.field.substr(7))) p.field = *m;
    } else if (starts_with(p.field, "scenario.")) {
      if (auto m = f.scenario.member_of(p.field.substr(9))) p.field = *m;
    } else if (starts_with(p.field, "mpc.")) {
      p.field = p.field.substr(4);
      if (const auto it2 = exact.find(p.field); it2 != exact.end()) p.field = f.*(it2->second);
    }
    out.push_back(std::move(p));
  }
  return InputError(std::move(out));
}

}  // namespace pitwall::api
