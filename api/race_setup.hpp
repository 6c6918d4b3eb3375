#pragma once
// What every race use case (plan, sweep, MPC step, simulation) starts from: the car, the rules
// and the lap-time maps of the race, resolved from a request and checked against each other
// (the maps' lookup and provenance checks: api/race_maps.hpp), the lap solver's setup for
// post-evaluating a race's laps, and the translation of engine field names in errors to the
// request's own. A lap kind that the race needs but has no map (pit stops without an in-lap
// map) is an error saying how to build it.
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/json_fields.hpp"
#include "api/map_build.hpp"
#include "api/map_use_cases.hpp"
#include "api/race_maps.hpp"
#include "engine/lap/lap_problem.hpp"
#include "engine/model/car.hpp"
#include "engine/model/error.hpp"
#include "engine/model/regulations.hpp"
#include "engine/race/race_events.hpp"
#include "engine/race/race_limits.hpp"

namespace pitwall::api {

// How each input is named in errors: flags for the CLI, "<source>: <json pointer>" for a request
// body. Engine fields ("fuel_load_kg", "measured.battery_j", "events.pit_stops[0].in_lap", ...)
// are translated to these (translate_race_error); the events' are looked up where the reader
// read them.
struct RaceFields {
  std::string track = "track";
  std::string car = "car";
  std::string regulations = "regulations";
  std::string grid = "grid";
  std::string step_m = "step_m";
  std::string laps = "laps";
  std::string fuel_kg = "fuel_kg";
  std::string battery_init_mj = "battery_init_mj";
  std::string final_battery_min_mj = "final_battery_min_mj";
  std::string final_fuel_min_kg = "final_fuel_min_kg";
  std::string map = "maps/normal";
  std::string in_lap_map = "maps/in_lap";
  std::string out_lap_map = "maps/out_lap";
  std::string safety_car_map = "maps/safety_car";
  std::string overtake_map = "maps/overtake";
  std::string pit_laps = "pit_laps";
  // The members the events and the scenario were read from, by engine field
  // ("pit_stops[0].in_lap" -> "<source>: events/pit_stops/0/in_lap").
  FieldPaths events;
  FieldPaths scenario;
  std::string from_kg = "from_kg";
  std::string to_kg = "to_kg";
  std::string points = "points";
  std::string lap = "lap";
  std::string fuel_used_mj = "fuel_used_mj";
  std::string battery_mj = "battery_mj";
  std::string plot = "plot";
};

// A map named by a file path or an id (or a unique id prefix), or given loaded (a server's
// upload, tests). Empty: looked up by the request's inputs.
struct RaceMapRef {
  std::string file_or_id;
  std::optional<StoredMap> loaded;
  bool empty() const { return file_or_id.empty() && !loaded; }
};

struct RaceMapRefs {
  RaceMapRef normal, in_lap, out_lap, safety_car, overtake;
};

// The inputs shared by every race request.
struct RaceBase {
  std::string track = "bahrain";  // built-in name or track / racing-line file
  std::string car = "f1-2021";
  std::string regulations = "f1-2014-2021";
  std::string grid;     // for looking maps up by their inputs; empty: each variant's default grid
  double step_m = 5.0;  // likewise
  std::optional<int> laps;                // N; default: the track's race laps (57 Bahrain)
  std::optional<double> fuel_kg;          // m_f; default: the race allowance (or the tank)
  std::optional<double> battery_init_mj;  // E_b at the start; default: full window (8)
  double final_battery_min_mj = 0.0;      // (9)
  double final_fuel_min_kg = 0.0;         // fuel reserve at the flag (6)
  RaceMapRefs maps;
  RaceFields fields;
};

inline constexpr int kRaceLapsMax = engine::kRaceLapsMax;

// A resolved map of one lap kind.
struct RaceMap {
  engine::LapKind kind = engine::LapKind::kNormal;
  StoredMap stored;
  engine::LapTimeModelPtr model;
  std::string how;  // "file", "id", "inputs", "loaded"
};

struct ResolvedRace {
  engine::Car car;
  engine::Regulations rules;
  engine::RaceSetup setup;  // maps of the kinds asked for; fuel load, car, window, ...
  std::vector<RaceMap> maps;
  double fuel_load_max_kg = 0.0;
  std::string fuel_load_max_source;  // "race fuel allowance" or "tank capacity"
  std::string fuel_load_source;      // "requested" or the max source
  nlohmann::json header;             // track, car, regulations, laps, fuel_load_kg, ..., maps
  std::vector<std::string> notes;
  RaceBase base;  // the request it was resolved from

  const RaceMap* map_of(engine::LapKind kind) const;
};

// N: the request's laps, else the track's race laps (track data, track_race_laps); InputError
// naming the laps field outside 1..kRaceLapsMax or for a track of unknown race laps, and the
// step field for a step outside the track sampling's range (the first checks of every race
// use case, so a flag is checked against the same limits as a body's member).
int race_laps(const RaceBase& base, std::vector<std::string>* notes = nullptr);

// Resolves car, rules and the maps of `kinds` (normal is always resolved). `why` says which
// laps need the non-normal kinds, for the missing-map message (e.g. {in_lap: "the pit stop at
// lap 10"}). Throws InputError naming the request's fields: unknown names, N outside
// 1..kRaceLapsMax, a fuel load above the tank or the allowance or putting the car above the
// map's mass range (below it is engine::race_problem's error, with the exact least fuel load that
// finishes), an initial battery energy outside the window, a map for another track, car, rules
// or variant, a missing map.
ResolvedRace resolve_race(const RaceBase& base, const std::set<engine::LapKind>& kinds,
                          const std::map<engine::LapKind, std::string>& why = {});

// The lap solver's setup for post-evaluating laps of `kind` on the map's track, car, rules and
// variant (battery path bounds on: the laps start from a given E_b,init, as in the map's
// battery-limit data).
engine::LapProblem lap_setup_for(const ResolvedRace& race, engine::LapKind kind);

// Engine field names -> the request's (see RaceFields); other fields are kept.
engine::InputError translate_race_error(const engine::InputError& e, const RaceFields& fields);

// Runs f; an InputError it throws is translated to the request's field names.
template <class F>
auto with_race_fields(const RaceFields& fields, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const engine::InputError& e) {
    throw translate_race_error(e, fields);
  }
}

}  // namespace pitwall::api
