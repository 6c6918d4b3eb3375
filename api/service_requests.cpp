#include "api/service_requests.hpp"

#include <cmath>
#include <vector>

#include "api/json_fields.hpp"
#include "engine/lap/lap_limits.hpp"
#include "engine/model/track_sampling.hpp"

namespace pitwall::api {

using engine::FieldProblem;
using engine::InputError;
using nlohmann::json;

namespace {

// The inputs' members of a map request; the caller finishes `top`.
MapInputs read_map_inputs(JsonFields& top, std::vector<FieldProblem>& problems) {
  MapInputs in;
  if (auto v = top.optional_text("track")) in.track = *v;
  if (auto v = top.optional_text("car")) in.car = *v;
  if (auto v = top.optional_text("regulations")) in.regulations = *v;
  if (auto v = top.optional_text("grid")) in.grid = *v;
  if (auto v = top.optional_text("variant")) in.variant = *v;
  FieldPaths paths;
  if (auto v = top.optional_engine_number(
          "step_m", engine::limit_named(engine::track_sampling_limit_table(), "step_m"), "step_m",
          paths))
    in.step_m = *v;
  for (auto& p : engine::TrackSampling{in.step_m}.problems(paths.bound_namer()))
    problems.push_back(std::move(p));
  return in;
}

// The "adaptive" member: the options `map build --adaptive` takes as flags, checked against
// the adaptive loop's limits (the engine's one table) at their members.
AdaptiveBuildRequest read_adaptive(JsonFields& a, const MapInputs& inputs,
                                   std::vector<FieldProblem>& problems) {
  AdaptiveBuildRequest req;
  req.inputs = inputs;
  const auto& limits = engine::adaptive_options_limit_table();
  FieldPaths paths;
  if (auto v = a.optional_engine_number(
          "target_rmse_s", engine::limit_named(limits, "target_rmse_s"), "target_rmse_s", paths))
    req.target_rmse_s = *v;
  if (auto v = a.optional_engine_whole("max_solves", engine::limit_named(limits, "max_solves"),
                                       "max_solves", paths))
    req.max_solves = *v;
  if (const json* g = a.member("validation_grid")) {
    if (g->is_null()) {
      req.validation_grid.clear();
    } else if (g->is_string() && !g->get<std::string>().empty()) {
      const auto name = g->get<std::string>();
      req.validation_grid = name == "none" ? "" : name;
    } else {
      a.problem("validation_grid", "must be a grid name or null",
                "a built-in grid name, or null (or \"none\") for no validation");
    }
  }
  engine::AdaptiveOptions options;
  options.target_rmse_s = req.target_rmse_s;
  options.max_solves = req.max_solves;
  engine::apply_limits(limits, options, paths.bound_namer(), "", problems);
  return req;
}

}  // namespace

MapInputs map_inputs_from_json(const json& body, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top(&body, source, "", problems);
  if (!top.valid()) throw InputError(source, "must be a JSON object (a map request)");
  auto in = read_map_inputs(top, problems);
  top.finish();
  if (!problems.empty()) throw InputError(std::move(problems));
  return in;
}

MapRequestBody map_request_from_json(const json& body, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top(&body, source, "", problems);
  if (!top.valid()) throw InputError(source, "must be a JSON object (a map request)");
  MapRequestBody out;
  out.inputs = read_map_inputs(top, problems);
  if (const json* a = top.member("adaptive"); a != nullptr && !a->is_null()) {
    JsonFields fields = top.object("adaptive");
    if (fields.valid()) {
      out.adaptive = read_adaptive(fields, out.inputs, problems);
      fields.finish();
    }
  }
  top.finish();
  if (!problems.empty()) throw InputError(std::move(problems));
  return out;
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
    const auto& inputs = engine::lap_inputs_limit_table();
    for (std::size_t i = 0; i < points->size(); ++i) {
      JsonFields p(&(*points)[i], source, "points/" + std::to_string(i), problems);
      if (!p.valid()) {
        problems.push_back({top.field("points/" + std::to_string(i)), "must be a JSON object",
                            "{fuel_mj, battery_mj, mass_kg, battery_init_mj}"});
        continue;
      }
      // A map's inputs are a lap's (engine/lap/lap_limits.hpp).
      FieldPaths paths;
      const auto read = [&](const char* key, const char* field, double scale) {
        return p.engine_number(key, engine::limit_named(inputs, field), field, paths, scale);
      };
      engine::MapInput in;
      in.fuel_j = read("fuel_mj", "fuel_j", 1e-6) * 1e6;
      in.battery_delta_j = read("battery_mj", "battery_delta_j", 1e-6) * 1e6;
      in.mass_kg = read("mass_kg", "mass_kg", 1.0);
      in.battery_init_j = read("battery_init_mj", "battery_init_j", 1e-6) * 1e6;
      p.finish();
      for (auto& q :
           engine::LapInputs{in.fuel_j, in.battery_delta_j, in.mass_kg, in.battery_init_j}.problems(
               paths.bound_namer()))
        problems.push_back(std::move(q));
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
