// The race requests' JSON bodies and the events / scenario files (api/race_use_cases.hpp):
// strict, every problem of a document reported together, each naming "<source>: <path>".
#include <algorithm>
#include <cmath>

#include "api/json_fields.hpp"
#include "api/race_use_cases.hpp"

namespace pitwall::api {
namespace {

using engine::FieldProblem;
using engine::InputError;
using nlohmann::json;

constexpr double kEnergyMaxMj = 1000.0;

// A whole number in [lo, hi]; 0 after a problem (recorded).
int whole(JsonFields& f, const std::string& key, int lo, int hi) {
  const double v = f.number(key, Range::closed(lo, hi));
  if (!std::isfinite(v)) return 0;
  if (std::floor(v) != v) {
    f.problem(key, "must be a whole number", std::to_string(lo) + ".." + std::to_string(hi));
    return 0;
  }
  return static_cast<int>(v);
}

// The source prefix without the path ("<source>: "), for nested readers.
struct Reader {
  std::string source;
  std::vector<FieldProblem>& problems;

  JsonFields at(const json* object, const std::string& path) {
    return JsonFields(object, source, path, problems);
  }
};

void read_events(const json& doc, const std::string& source, const std::string& path,
                 std::vector<FieldProblem>& problems, engine::RaceEvents& events,
                 const char* forced_key) {
  Reader r{source, problems};
  JsonFields top = r.at(&doc, path);
  auto array = [&](const std::string& key, auto read) {
    const json* a = top.member(key);
    if (a == nullptr) return;
    if (!a->is_array()) {
      top.problem(key, "must be an array", "a JSON array of objects");
      return;
    }
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string sub = (path.empty() ? "" : path + "/") + key + "/" + std::to_string(i);
      if (!(*a)[i].is_object()) {
        problems.push_back({source + ": " + sub, "must be a JSON object", "an object"});
        continue;
      }
      JsonFields item = r.at(&(*a)[i], sub);
      read(item);
      item.finish();
    }
  };
  array("pit_stops",
        [&](JsonFields& f) { events.pit_stops.push_back({whole(f, "in_lap", 1, kRaceLapsMax)}); });
  array("safety_cars", [&](JsonFields& f) {
    const int first = whole(f, "first_lap", 1, kRaceLapsMax);
    const int last = whole(f, "last_lap", 1, kRaceLapsMax);
    events.safety_cars.push_back({first, last});
  });
  array(forced_key, [&](JsonFields& f) {
    engine::ForcedAllocation a;
    a.lap = whole(f, "lap", 1, kRaceLapsMax);
    if (auto v = f.optional_number("fuel_mj", Range::non_negative(kEnergyMaxMj)))
      a.fuel_j = *v * 1e6;
    if (auto v = f.optional_number("battery_mj", Range::closed(-kEnergyMaxMj, kEnergyMaxMj)))
      a.battery_delta_j = *v * 1e6;
    if (!a.fuel_j && !a.battery_delta_j)
      f.problem("fuel_mj", "an allocation needs fuel_mj, battery_mj or both", "at least one");
    events.forced.push_back(a);
  });
  top.finish();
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
  f.pit_laps = top.field("pit_laps");
  f.events = top.field("events") + "/";
  f.scenario = top.field("scenario") + "/";
  f.from_kg = top.field("from_kg");
  f.to_kg = top.field("to_kg");
  f.points = top.field("points");
  f.lap = top.field("lap");
  f.fuel_used_mj = top.field("fuel_used_mj");
  f.battery_mj = top.field("battery_mj");
  return f;
}

// The members every race request has.
RaceBase read_base(JsonFields& top) {
  RaceBase b;
  b.fields = body_fields(top);
  if (auto v = top.optional_text("track")) b.track = *v;
  if (auto v = top.optional_text("car")) b.car = *v;
  if (auto v = top.optional_text("regulations")) b.regulations = *v;
  if (auto v = top.optional_text("grid")) b.grid = *v;
  if (auto v = top.optional_number("step_m", Range::closed(0.5, 50.0))) b.step_m = *v;
  if (top.member("laps") != nullptr) b.laps = whole(top, "laps", 1, kRaceLapsMax);
  b.fuel_kg = top.optional_number("fuel_kg", Range::non_negative(1000.0));
  b.battery_init_mj = top.optional_number("battery_init_mj", Range::non_negative(kEnergyMaxMj));
  if (auto v = top.optional_number("final_battery_min_mj", Range::non_negative(kEnergyMaxMj)))
    b.final_battery_min_mj = *v;
  if (auto v = top.optional_number("final_fuel_min_kg", Range::non_negative(1000.0)))
    b.final_fuel_min_kg = *v;
  if (top.member("maps") != nullptr) {
    JsonFields maps = top.object("maps");
    if (auto v = maps.optional_text("normal")) b.maps.normal.file_or_id = *v;
    if (auto v = maps.optional_text("in_lap")) b.maps.in_lap.file_or_id = *v;
    if (auto v = maps.optional_text("out_lap")) b.maps.out_lap.file_or_id = *v;
    if (auto v = maps.optional_text("safety_car")) b.maps.safety_car.file_or_id = *v;
    maps.finish();
  }
  return b;
}

std::vector<int> read_pit_laps(JsonFields& top) {
  std::vector<int> laps;
  const json* a = top.member("pit_laps");
  if (a == nullptr) return laps;
  if (!a->is_array()) {
    top.problem("pit_laps", "must be an array of in-lap numbers", "e.g. [10, 35]");
    return laps;
  }
  for (std::size_t i = 0; i < a->size(); ++i) {
    const json& v = (*a)[i];
    if (!v.is_number_integer() || v.get<long>() < 1 || v.get<long>() > kRaceLapsMax) {
      top.problem("pit_laps/" + std::to_string(i), "must be a lap number",
                  "1.." + std::to_string(kRaceLapsMax));
      continue;
    }
    laps.push_back(v.get<int>());
  }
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

}  // namespace

engine::RaceEvents race_events_from_json(const json& doc, const std::string& source) {
  if (!doc.is_object()) throw InputError(source, "must be a JSON object (race events)");
  std::vector<FieldProblem> problems;
  engine::RaceEvents e;
  read_events(doc, source, "", problems, e, "forced");
  if (!problems.empty()) throw InputError(problems);
  return e;
}

engine::SimulationScenario scenario_from_json(const json& doc, const std::string& source) {
  if (!doc.is_object()) throw InputError(source, "must be a JSON object (a race scenario)");
  std::vector<FieldProblem> problems;
  engine::RaceEvents e;
  read_events(doc, source, "", problems, e, "overrides");
  if (!problems.empty()) throw InputError(problems);
  return {e.pit_stops, e.safety_cars, e.forced};
}

PlanRequest plan_request_from_json(const json& body, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top = top_of(body, source, problems, "a race plan request");
  PlanRequest req;
  req.race = read_base(top);
  req.pit_laps = read_pit_laps(top);
  if (auto v = top.optional_boolean("post_evaluate")) req.post_evaluation.enabled = *v;
  finish(top, problems);
  return req;
}

SweepRequest sweep_request_from_json(const json& body, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top = top_of(body, source, problems, "a fuel-load sweep request");
  SweepRequest req;
  req.race = read_base(top);
  req.pit_laps = read_pit_laps(top);
  req.from_kg = top.optional_number("from_kg", Range::non_negative(1000.0));
  req.to_kg = top.optional_number("to_kg", Range::non_negative(1000.0));
  if (top.member("points") != nullptr) req.points = whole(top, "points", 2, kSweepPointsMax);
  if (auto v = top.optional_boolean("refine")) req.refine = *v;
  if (auto v = top.optional_number("refine_tolerance_kg", Range::closed(0.001, 10.0)))
    req.refine_tolerance_kg = *v;
  finish(top, problems);
  return req;
}

MpcStepRequest mpc_step_request_from_json(const json& body, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top = top_of(body, source, problems, "an MPC step request");
  MpcStepRequest req;
  req.race = read_base(top);
  req.lap = whole(top, "lap", 1, kRaceLapsMax);
  req.fuel_used_mj = top.number("fuel_used_mj", Range::non_negative(1e5));
  req.battery_mj = top.number("battery_mj", Range::closed(-kEnergyMaxMj, kEnergyMaxMj));
  if (const json* e = top.member("events")) {
    if (!e->is_object()) {
      top.problem("events", "must be a JSON object", "{pit_stops, safety_cars, forced}");
    } else {
      read_events(*e, source, "events", problems, req.events, "forced");
    }
  }
  finish(top, problems);
  return req;
}

SimulateRequest simulate_request_from_json(const json& body, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top = top_of(body, source, problems, "an MPC simulation request");
  SimulateRequest req;
  req.race = read_base(top);
  if (const json* s = top.member("scenario")) {
    if (!s->is_object()) {
      top.problem("scenario", "must be a JSON object", "{pit_stops, safety_cars, overrides}");
    } else {
      engine::RaceEvents e;
      read_events(*s, source, "scenario", problems, e, "overrides");
      req.scenario = engine::SimulationScenario{e.pit_stops, e.safety_cars, e.forced};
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
