// The race requests' JSON bodies and the events / scenario files (api/race_use_cases.hpp):
// strict, every problem of a document reported together, each naming "<source>: <path>".
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "api/json_fields.hpp"
#include "api/race_direct_use_case.hpp"
#include "api/race_use_cases.hpp"
#include "engine/model/track_sampling.hpp"
#include "engine/race/race_limits.hpp"

namespace pitwall::api {
namespace {

using engine::FieldProblem;
using engine::InputError;
using nlohmann::json;

constexpr double kMjPerJ = 1e-6;

const engine::FieldLimit& setup_limit(const char* field) {
  return engine::limit_named(engine::race_setup_limit_table(), field);
}

// The source prefix without the path ("<source>: "), for nested readers.
struct Reader {
  std::string source;
  std::vector<FieldProblem>& problems;

  JsonFields at(const json* object, const std::string& path) {
    return JsonFields(object, source, path, problems);
  }
};

// Reads the events into `events` and binds each engine field (engine::event_field) to the
// member it came from in `paths`; their ranges are RaceEvents::problems(). `forced_key` is the
// list of forced allocations ("forced", or "overrides" in a scenario).
void read_events(const json& doc, const std::string& source, const std::string& path,
                 std::vector<FieldProblem>& problems, engine::RaceEvents& events,
                 const char* forced_key, FieldPaths& paths) {
  Reader r{source, problems};
  JsonFields top = r.at(&doc, path);
  auto array = [&](const std::string& key, const char* list, auto read) {
    const json* a = top.member(key);
    if (a == nullptr) return;
    if (!a->is_array()) {
      top.problem(key, "must be an array", "a JSON array of objects");
      return;
    }
    for (std::size_t i = 0; i < a->size(); ++i) {
      JsonFields item = top.element(key, i);
      if (!item.valid()) {
        top.problem(json_pointer_token(key) + "/" + std::to_string(i), "must be a JSON object",
                    "an object");
        continue;
      }
      const std::string name = engine::event_field(list, i);
      paths.bind(name, {item.field(""), name, 1.0}, true);
      read(item, name + ".");
      item.finish();
    }
  };
  const auto& pit = engine::pit_stop_limit_table();
  const auto& sc = engine::safety_car_limit_table();
  const auto& forced = engine::forced_allocation_limit_table();
  array("pit_stops", "pit_stops", [&](JsonFields& f, const std::string& at) {
    events.pit_stops.push_back(
        {f.engine_whole("in_lap", engine::limit_named(pit, "in_lap"), at + "in_lap", paths)});
  });
  // Safety-car and Overtake periods (2026) alike: a LapPeriod, the same limit rows.
  const auto period = [&](const char* key, std::vector<engine::LapPeriod>& out) {
    array(key, key, [&](JsonFields& f, const std::string& at) {
      const int first = f.engine_whole("first_lap", engine::limit_named(sc, "first_lap"),
                                       at + "first_lap", paths);
      const int last =
          f.engine_whole("last_lap", engine::limit_named(sc, "last_lap"), at + "last_lap", paths);
      out.push_back({first, last});
    });
  };
  period("safety_cars", events.safety_cars);
  period("overtakes", events.overtakes);
  array(forced_key, "forced", [&](JsonFields& f, const std::string& at) {
    engine::ForcedAllocation a;
    a.lap = f.engine_whole("lap", engine::limit_named(forced, "lap"), at + "lap", paths);
    if (auto v = f.optional_engine_number("fuel_mj", engine::limit_named(forced, "fuel_j"),
                                          at + "fuel_j", paths, kMjPerJ))
      a.fuel_j = *v * 1e6;
    if (auto v =
            f.optional_engine_number("battery_mj", engine::limit_named(forced, "battery_delta_j"),
                                     at + "battery_delta_j", paths, kMjPerJ))
      a.battery_delta_j = *v * 1e6;
    if (!a.fuel_j && !a.battery_delta_j)
      f.problem("fuel_mj", "an allocation needs fuel_mj, battery_mj or both", "at least one");
    events.forced.push_back(a);
  });
  top.finish();
  for (auto& p : events.problems(paths.bound_namer())) problems.push_back(std::move(p));
}

RaceFields body_fields(const JsonFields& top) {
  RaceFields f;
  f.track = top.field("track");
  f.car = top.field("car");
  f.regulations = top.field("regulations");
  f.grid = top.field("grid");
  f.step_m = top.field("step_m");
  f.laps = top.field("laps");
  f.fuel_kg = top.field("fuel_kg");
  f.battery_init_mj = top.field("battery_init_mj");
  f.final_battery_min_mj = top.field("final_battery_min_mj");
  f.final_fuel_min_kg = top.field("final_fuel_min_kg");
  f.map = top.field("maps/normal");
  f.in_lap_map = top.field("maps/in_lap");
  f.out_lap_map = top.field("maps/out_lap");
  f.safety_car_map = top.field("maps/safety_car");
  f.overtake_map = top.field("maps/overtake");
  f.pit_laps = top.field("pit_laps");
  f.from_kg = top.field("from_kg");
  f.to_kg = top.field("to_kg");
  f.points = top.field("points");
  f.lap = top.field("lap");
  f.fuel_used_mj = top.field("fuel_used_mj");
  f.battery_mj = top.field("battery_mj");
  return f;
}

// The members every race request has; their ranges are the track sampling's and the race
// setup's (engine/race/race_limits.hpp).
// A member naming one of a few choices: `set` parses it (throwing InputError for any other),
// and a bad one is the member's problem with the choices as its limit.
template <typename Set>
void read_choice(JsonFields& top, const std::string& key, const std::string& choices, Set&& set) {
  if (auto v = top.optional_text(key)) {
    try {
      set(*v);
    } catch (const InputError&) {
      top.problem(key, "is '" + *v + "'", choices);
    }
  }
}

RaceBase read_base(JsonFields& top) {
  RaceBase b;
  b.fields = body_fields(top);
  FieldPaths paths;
  if (auto v = top.optional_text("track")) b.track = *v;
  if (auto v = top.optional_text("car")) b.car = *v;
  if (auto v = top.optional_text("regulations")) b.regulations = *v;
  if (auto v = top.optional_text("grid")) b.grid = *v;
  if (auto v = top.optional_engine_number(
          "step_m", engine::limit_named(engine::track_sampling_limit_table(), "step_m"), "step_m",
          paths))
    b.step_m = *v;
  b.laps = top.optional_engine_whole("laps", setup_limit("laps"), "laps", paths);
  b.fuel_kg =
      top.optional_engine_number("fuel_kg", setup_limit("fuel_load_kg"), "fuel_load_kg", paths);
  b.battery_init_mj = top.optional_engine_number(
      "battery_init_mj", setup_limit("initial_battery_j"), "initial_battery_j", paths, kMjPerJ);
  if (auto v =
          top.optional_engine_number("final_battery_min_mj", setup_limit("final_battery_min_j"),
                                     "final_battery_min_j", paths, kMjPerJ))
    b.final_battery_min_mj = *v;
  if (auto v = top.optional_engine_number("final_fuel_min_kg", setup_limit("final_fuel_min_kg"),
                                          "final_fuel_min_kg", paths))
    b.final_fuel_min_kg = *v;
  if (top.member("maps") != nullptr) {
    JsonFields maps = top.object("maps");
    if (auto v = maps.optional_text("normal")) b.maps.normal.file_or_id = *v;
    if (auto v = maps.optional_text("in_lap")) b.maps.in_lap.file_or_id = *v;
    if (auto v = maps.optional_text("out_lap")) b.maps.out_lap.file_or_id = *v;
    if (auto v = maps.optional_text("overtake")) b.maps.overtake.file_or_id = *v;
    if (auto v = maps.optional_text("safety_car")) b.maps.safety_car.file_or_id = *v;
    maps.finish();
  }
  // Only the members given are checked (the rest take their defaults later).
  const engine::FieldNamer namer = paths.bound_namer();
  for (auto& p : engine::TrackSampling{b.step_m}.problems(namer)) top.problems().push_back(p);
  engine::RaceSetup setup;
  setup.laps = b.laps.value_or(0);
  setup.fuel_load_kg = b.fuel_kg.value_or(0.0);
  if (b.battery_init_mj) setup.initial_battery_j = *b.battery_init_mj * 1e6;
  setup.final_battery_min_j = b.final_battery_min_mj * 1e6;
  setup.final_fuel_min_kg = b.final_fuel_min_kg;
  for (auto& p : setup.problems(namer)) top.problems().push_back(p);
  return b;
}

// In-laps of pit stops, each within the pit stop's limit.
std::vector<int> read_pit_laps(JsonFields& top) {
  std::vector<int> laps;
  const json* a = top.member("pit_laps");
  if (a == nullptr) return laps;
  if (!a->is_array()) {
    top.problem("pit_laps", "must be an array of in-lap numbers", "e.g. [10, 35]");
    return laps;
  }
  const engine::FieldLimit& limit = engine::limit_named(engine::pit_stop_limit_table(), "in_lap");
  engine::RaceEvents stops;
  FieldPaths paths;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const json& v = (*a)[i];
    const std::string at = "pit_laps/" + std::to_string(i);
    if (!v.is_number_integer()) {
      top.problem(at, "must be a lap number", engine::limit_text(limit, "in_lap"));
      continue;
    }
    const auto lap = v.get<long long>();
    const std::string name = engine::event_field("pit_stops", stops.pit_stops.size(), "in_lap");
    paths.bind(name, {top.field(at), "in_lap", 1.0}, true);
    if (lap < std::numeric_limits<int>::min() || lap > std::numeric_limits<int>::max()) {
      // No int holds it, so no pit stop: the limit says so here.
      if (auto p =
              engine::limit_problem(limit, static_cast<double>(lap), paths.bound_namer(), name))
        top.problems().push_back(*p);
      continue;
    }
    stops.pit_stops.push_back({static_cast<int>(lap)});
  }
  for (auto& p : stops.problems(paths.bound_namer())) top.problems().push_back(p);
  for (const auto& stop : stops.pit_stops) laps.push_back(stop.in_lap);
  return laps;
}

JsonFields top_of(const json& body, const std::string& source, std::vector<FieldProblem>& problems,
                  const char* what) {
  JsonFields top(&body, source, "", problems);
  if (!top.valid() || !body.is_object())
    throw InputError(source, std::string("must be a JSON object (") + what + ")");
  return top;
}

void finish(JsonFields& top, std::vector<FieldProblem>& problems) {
  top.finish();
  if (!problems.empty()) throw InputError(problems);
}

// An MPC step's measurement: lap k, the fuel used so far (member `fuel_key`: "fuel_used_mj" in
// a step request, "fuel_mj" in a session's lap measurement) and the battery energy, each named
// where it was read; `events` (may be null) the events known so far, at "events".
void read_measurement(JsonFields& m, const char* fuel_key, const json* events,
                      const std::string& source, std::vector<FieldProblem>& problems,
                      MpcStepRequest& req) {
  RaceFields& f = req.race.fields;
  f.lap = m.field("lap");
  f.fuel_used_mj = m.field(fuel_key);
  f.battery_mj = m.field("battery_mj");
  const auto& table = engine::mpc_measurement_limit_table();
  FieldPaths paths;
  req.lap = m.engine_whole("lap", engine::limit_named(table, "lap"), "lap", paths);
  req.fuel_used_mj = m.engine_number(fuel_key, engine::limit_named(table, "fuel_used_j"),
                                     "fuel_used_j", paths, kMjPerJ);
  req.battery_mj = m.engine_number("battery_mj", engine::limit_named(table, "battery_j"),
                                   "battery_j", paths, kMjPerJ);
  engine::MpcMeasurement measured{req.lap, req.fuel_used_mj * 1e6, req.battery_mj * 1e6};
  for (auto& p : measured.problems(paths.bound_namer())) problems.push_back(std::move(p));
  if (events == nullptr) return;
  if (!events->is_object()) {
    m.problem("events", "must be a JSON object", "{pit_stops, safety_cars, overtakes, forced}");
  } else {
    read_events(*events, source, "events", problems, req.events, "forced", f.events);
  }
}

}  // namespace

engine::RaceEvents race_events_from_json(const json& doc, const std::string& source,
                                         FieldPaths* paths) {
  if (!doc.is_object()) throw InputError(source, "must be a JSON object (race events)");
  std::vector<FieldProblem> problems;
  engine::RaceEvents e;
  FieldPaths local;
  read_events(doc, source, "", problems, e, "forced", paths != nullptr ? *paths : local);
  if (!problems.empty()) throw InputError(problems);
  return e;
}

engine::SimulationScenario scenario_from_json(const json& doc, const std::string& source,
                                              FieldPaths* paths) {
  if (!doc.is_object()) throw InputError(source, "must be a JSON object (a race scenario)");
  std::vector<FieldProblem> problems;
  engine::RaceEvents e;
  FieldPaths local;
  read_events(doc, source, "", problems, e, "overrides", paths != nullptr ? *paths : local);
  if (!problems.empty()) throw InputError(problems);
  return {e.pit_stops, e.safety_cars, e.forced, e.overtakes};
}

PlanRequest plan_request_from_json(const json& body, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top = top_of(body, source, problems, "a race plan request");
  PlanRequest req;
  req.race = read_base(top);
  req.pit_laps = read_pit_laps(top);
  if (auto v = top.optional_boolean("post_evaluate")) req.post_evaluation.enabled = *v;
  read_choice(top, "heuristic", "equal-split | hold-mid-window",
              [&](const std::string& v) { req.heuristic = parse_heuristic_rule(v, "heuristic"); });
  finish(top, problems);
  return req;
}

DirectRaceRequest direct_race_request_from_json(const json& body, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top = top_of(body, source, problems, "a direct race request");
  DirectRaceRequest req;
  req.race = read_base(top);
  req.pit_laps = read_pit_laps(top);
  // The track sampling's step range (engine/model/track_sampling.hpp).
  if (auto v = top.optional_number("direct_step_m", Range{0.5, 50.0, true, false}))
    req.direct_step_m = *v;
  if (auto v = top.optional_number("time_limit_s", Range{0.0, 86400.0, true, false}))
    req.time_limit_s = *v;
  if (auto v = top.optional_boolean("post_evaluate")) req.post_evaluation.enabled = *v;
  read_choice(top, "mass_model", "continuous | lap-start",
              [&](const std::string& v) { req.mass_model = parse_mass_model(v, "mass_model"); });
  finish(top, problems);
  return req;
}

SweepRequest sweep_request_from_json(const json& body, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top = top_of(body, source, problems, "a fuel-load sweep request");
  SweepRequest req;
  req.race = read_base(top);
  req.pit_laps = read_pit_laps(top);
  const auto& table = engine::fuel_sweep_limit_table();
  FieldPaths paths;
  req.from_kg = top.optional_engine_number("from_kg", engine::limit_named(table, "fuel_min_kg"),
                                           "fuel_min_kg", paths);
  req.to_kg = top.optional_engine_number("to_kg", engine::limit_named(table, "fuel_max_kg"),
                                         "fuel_max_kg", paths);
  if (auto v = top.optional_engine_whole("points", engine::limit_named(table, "points"), "points",
                                         paths))
    req.points = *v;
  if (auto v = top.optional_boolean("refine")) req.refine = *v;
  if (auto v = top.optional_engine_number("refine_tolerance_kg",
                                          engine::limit_named(table, "refine_tolerance_kg"),
                                          "refine_tolerance_kg", paths))
    req.refine_tolerance_kg = *v;
  // The sweep's own limits, for the members given (the range's defaults follow from the race).
  engine::FuelSweepOptions sweep;
  sweep.fuel_min_kg = req.from_kg.value_or(0.0);
  sweep.fuel_max_kg = req.to_kg.value_or(0.0);
  sweep.points = req.points;
  sweep.refine_tolerance_kg = req.refine_tolerance_kg;
  for (auto& p : sweep.problems(paths.bound_namer())) problems.push_back(std::move(p));
  finish(top, problems);
  return req;
}

MpcStepRequest mpc_step_request_from_json(const json& body, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top = top_of(body, source, problems, "an MPC step request");
  MpcStepRequest req;
  req.race = read_base(top);
  read_measurement(top, "fuel_used_mj", top.member("events"), source, problems, req);
  finish(top, problems);
  return req;
}

MpcStepRequest mpc_lap_request_from_json(const json& definition, const json& measurement,
                                         const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields m = top_of(measurement, source, problems, "a lap measurement");
  // A measurement cannot redefine the race: its other members are refused before anything.
  for (const char* key : {"lap", "fuel_mj", "battery_mj", "events"}) m.member(key);
  m.finish();
  if (!problems.empty()) throw InputError(std::move(problems));
  JsonFields race = top_of(definition, source, problems, "an MPC session's race");
  MpcStepRequest req;
  req.race = read_base(race);
  // The definition's pit stops are known events of every step, unless the measurement gives
  // its own; post_evaluate is not for a step.
  std::optional<json> events;
  if (measurement.contains("events")) events = measurement["events"];
  if (const json* pits = race.member("pit_laps"); pits != nullptr && pits->is_array()) {
    if (!events || !events->is_object()) events = json::object();
    if (!events->contains("pit_stops")) {
      (*events)["pit_stops"] = json::array();
      for (const auto& lap : *pits) (*events)["pit_stops"].push_back({{"in_lap", lap}});
    }
  }
  race.member("post_evaluate");
  race.finish();
  read_measurement(m, "fuel_mj", events ? &*events : nullptr, source, problems, req);
  finish(m, problems);
  return req;
}

SimulateRequest simulate_request_from_json(const json& body, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top = top_of(body, source, problems, "an MPC simulation request");
  SimulateRequest req;
  req.race = read_base(top);
  if (const json* s = top.member("scenario")) {
    if (!s->is_object()) {
      top.problem("scenario", "must be a JSON object",
                  "{pit_stops, safety_cars, overtakes, overrides}");
    } else {
      engine::RaceEvents e;
      read_events(*s, source, "scenario", problems, e, "overrides", req.race.fields.scenario);
      req.scenario = engine::SimulationScenario{e.pit_stops, e.safety_cars, e.forced, e.overtakes};
    }
  }
  if (auto v = top.optional_boolean("post_evaluate")) req.post_evaluation.enabled = *v;
  finish(top, problems);
  return req;
}

std::vector<int> parse_lap_list(const std::string& text, const std::string& field) {
  std::vector<int> out;
  if (text.empty()) return out;
  for (std::size_t b = 0;;) {
    const std::size_t e = std::min(text.find(',', b), text.size());
    const std::string item = text.substr(b, e - b);
    std::size_t used = 0;
    long v = 0;
    try {
      v = std::stol(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || v < 1 || v > kRaceLapsMax) {
      throw InputError(field, "'" + item + "' is not a lap number (give e.g. 10,35)",
                       "whole numbers 1.." + std::to_string(kRaceLapsMax));
    }
    out.push_back(static_cast<int>(v));
    if (e == text.size()) break;
    b = e + 1;
  }
  return out;
}

}  // namespace pitwall::api
