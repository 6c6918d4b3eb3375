#include "api/service_requests.hpp"

#include <cmath>
#include <vector>

#include "api/json_fields.hpp"
#include "api/race_use_cases.hpp"

namespace pitwall::api {
namespace {

using engine::FieldProblem;
using engine::InputError;
using nlohmann::json;

// The measurement's name for the fuel used so far and the step request's.
constexpr const char* kFuelMeasured = "fuel_mj";
constexpr const char* kFuelUsed = "fuel_used_mj";

}  // namespace

std::string mpc_measurement_names(std::string text) {
  const std::string from = kFuelUsed;
  for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at)) {
    text.replace(at, from.size(), kFuelMeasured);
  }
  return text;
}

json mpc_step_body(const json& definition, const json& measurement, const std::string& source) {
  {
    std::vector<FieldProblem> problems;
    JsonFields m(&measurement, source, "", problems);
    if (!m.valid()) throw InputError(source, "must be a JSON object (a lap measurement)");
    for (const char* key : {"lap", kFuelMeasured, "battery_mj", "events"}) m.member(key);
    m.finish();  // anything else: "is not a known field", naming it
    if (!problems.empty()) throw InputError(std::move(problems));
  }
  json body = definition;
  body.erase("pit_laps");
  body.erase("post_evaluate");
  for (const auto& [k, v] : measurement.items()) body[k == kFuelMeasured ? kFuelUsed : k] = v;
  // Pit stops of the definition are known events of every step.
  if (definition.contains("pit_laps") && definition["pit_laps"].is_array()) {
    auto& events = body["events"];
    if (!events.is_object()) events = json::object();
    if (!events.contains("pit_stops")) {
      events["pit_stops"] = json::array();
      for (const auto& lap : definition["pit_laps"])
        events["pit_stops"].push_back({{"in_lap", lap}});
    }
  }
  try {
    mpc_step_request_from_json(body, source);
  } catch (const InputError& e) {
    std::vector<FieldProblem> problems;
    for (const auto& p : e.problems())
      problems.push_back({mpc_measurement_names(p.field), mpc_measurement_names(p.message),
                          mpc_measurement_names(p.limit)});
    throw InputError(std::move(problems));
  }
  return body;
}

MapInputs map_inputs_from_json(const json& body, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top(&body, source, "", problems);
  if (!top.valid()) throw InputError(source, "must be a JSON object (a map request)");
  MapInputs in;
  if (auto v = top.optional_text("track")) in.track = *v;
  if (auto v = top.optional_text("car")) in.car = *v;
  if (auto v = top.optional_text("regulations")) in.regulations = *v;
  if (auto v = top.optional_text("grid")) in.grid = *v;
  if (auto v = top.optional_text("variant")) in.variant = *v;
  if (auto v = top.optional_number("step_m", Range::closed(0.5, 50.0))) in.step_m = *v;
  top.finish();
  if (!problems.empty()) throw InputError(std::move(problems));
  return in;
}

MapEvalRequest map_eval_request_from_json(const json& body, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top(&body, source, "", problems);
  if (!top.valid()) throw InputError(source, "must be a JSON object (a map evaluation)");
  MapEvalRequest req;
  const json* points = top.member("points");
  if (points == nullptr || !points->is_array() || points->empty() ||
      points->size() > kMapEvalPointsMax) {
    top.problem("points", "must be a non-empty array of points",
                "1.." + std::to_string(kMapEvalPointsMax) + " points");
  } else {
    for (std::size_t i = 0; i < points->size(); ++i) {
      JsonFields p(&(*points)[i], source, "points/" + std::to_string(i), problems);
      if (!p.valid()) {
        problems.push_back({top.field("points/" + std::to_string(i)), "must be a JSON object",
                            "{fuel_mj, battery_mj, mass_kg, battery_init_mj}"});
        continue;
      }
      engine::MapInput in;
      in.fuel_j = p.number("fuel_mj", Range::positive(500.0)) * 1e6;
      in.battery_delta_j = p.number("battery_mj", Range::closed(-100.0, 100.0)) * 1e6;
      in.mass_kg = p.number("mass_kg", Range::positive(5000.0));
      in.battery_init_j = p.number("battery_init_mj", Range::closed(0.0, 100.0)) * 1e6;
      p.finish();
      req.points.push_back(in);
    }
  }
  if (auto d = top.optional_boolean("derivatives")) req.derivatives = *d;
  top.finish();
  if (!problems.empty()) throw InputError(std::move(problems));
  return req;
}

json downsample_trajectory(const json& trajectory, std::size_t samples) {
  if (samples == 0 || !trajectory.is_object()) return trajectory;
  json out = json::object();
  for (const auto& [key, value] : trajectory.items()) {
    if (!value.is_array() || value.size() <= samples || samples < 2) {
      out[key] =
          (value.is_array() && samples == 1 && !value.empty()) ? json::array({value[0]}) : value;
      continue;
    }
    json cut = json::array();
    const std::size_t n = value.size();
    for (std::size_t i = 0; i < samples; ++i) {
      // Evenly spaced over [0, n - 1], rounded to the nearest node: first and last kept.
      const auto k = static_cast<std::size_t>(std::llround(
          static_cast<double>(i) * static_cast<double>(n - 1) / static_cast<double>(samples - 1)));
      cut.push_back(value[k]);
    }
    out[key] = std::move(cut);
  }
  return out;
}

}  // namespace pitwall::api
