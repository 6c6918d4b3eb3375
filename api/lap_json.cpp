#include "api/lap_json.hpp"

#include <cmath>

#include "api/car_io.hpp"
#include "api/json_fields.hpp"
#include "engine/lap/lap_limits.hpp"

namespace pitwall::api {
namespace {

using engine::FieldProblem;
using nlohmann::json;

std::vector<double> number_array(JsonFields& f, const std::string& key, std::size_t size) {
  std::vector<double> out;
  const json* a = f.member(key);
  if (a == nullptr || !a->is_array() || a->size() != size) {
    f.problem(key, "must be an array of " + std::to_string(size) + " numbers", "");
    return out;
  }
  out.reserve(size);
  for (const auto& v : *a) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      f.problem(key, "holds a value that is not a finite number", "");
      return {};
    }
    out.push_back(v.get<double>());
  }
  return out;
}

}  // namespace

json to_json(const engine::Track& track) {
  return json{{"name", track.name},
              {"length_m", track.length_m},
              {"step_m", track.step_m},
              {"samples", track.size()},
              {"curvature_per_m", track.curvature_per_m},
              {"slope_rad", track.slope_rad},
              {"pit_entry_m", track.pit_entry_m},
              {"pit_exit_m", track.pit_exit_m}};
}

engine::Track sampled_track_from_json(const json& doc, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields f(&doc, source, "", problems);
  engine::Track t;
  t.name = f.text("name");
  t.length_m = f.number("length_m", Range::positive(1e6));
  t.step_m = f.number("step_m", Range::positive(1e3));
  const double samples = f.number("samples", Range::closed(4, 1e7));
  const auto n = std::isfinite(samples) ? static_cast<std::size_t>(samples) : 0;
  t.curvature_per_m = number_array(f, "curvature_per_m", n);
  t.slope_rad = number_array(f, "slope_rad", n);
  t.pit_entry_m = f.number("pit_entry_m", Range::closed(-1, 1e6));
  t.pit_exit_m = f.number("pit_exit_m", Range::closed(-1, 1e6));
  // Active-aero zones: present only where they change the problem (lap_setup_to_json).
  if (const json* zones = f.member("straight_mode_zones"); zones != nullptr) {
    if (!zones->is_array()) f.problem("straight_mode_zones", "must be an array", "");
    for (std::size_t i = 0; zones->is_array() && i < zones->size(); ++i) {
      JsonFields z = f.element("straight_mode_zones", i);
      const double start = z.number("start_m", Range::closed(0, 1e6));
      const double end = z.number("end_m", Range::closed(0, 1e6));
      z.finish();
      t.straight_mode_zones.push_back({start, end});
    }
  }
  f.finish();
  if (!problems.empty()) throw engine::InputError(problems);
  if (std::abs(static_cast<double>(n) * t.step_m - t.length_m) > 1e-6 * t.length_m) {
    throw engine::InputError(source + ": samples", "samples * step_m must equal length_m",
                             "|n step - S| <= 1e-6 S");
  }
  t.s_m.resize(n);
  for (std::size_t i = 0; i < n; ++i) t.s_m[i] = static_cast<double>(i) * t.step_m;
  return t;
}

const char* variant_name(const engine::LapVariant& v) {
  switch (v.pit) {
    case engine::PitVariant::kInLap:
      return v.battery_path_bounds ? "in-lap-bounds" : "in-lap";
    case engine::PitVariant::kOutLap:
      return v.battery_path_bounds ? "out-lap-bounds" : "out-lap";
    case engine::PitVariant::kNone:
      break;
  }
  return v.battery_path_bounds ? "bounds" : "nominal";
}

json to_json(const engine::LapOptions& o) {
  json j{{"tolerance", o.tolerance},
         {"max_iterations", o.max_iterations},
         {"max_cpu_time_s", o.max_cpu_time_s},
         {"brake_balance_tolerance_w", o.relaxation.brake_balance_tolerance_w},
         {"mgu_k_split_weight_s", o.relaxation.mgu_k_split_weight_s},
         {"control_regularization_s", o.relaxation.control_regularization_s},
         {"ipopt_options", o.ipopt_options},
         {"mumps_pivot_order", o.mumps_pivot_order}};
  return j;
}

engine::LapOptions lap_options_from_json(const json& doc, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields f(&doc, source, "", problems);
  FieldPaths paths;
  const auto& table = engine::lap_options_limit_table();
  // Member `key` into option `field`; the range is the engine's (engine/lap/lap_limits.hpp).
  const auto read = [&](const char* key, const char* field) {
    return f.engine_number(key, engine::limit_named(table, field), field, paths);
  };
  engine::LapOptions o;
  o.tolerance = read("tolerance", "tolerance");
  o.max_iterations = f.engine_whole("max_iterations", engine::limit_named(table, "max_iterations"),
                                    "max_iterations", paths);
  o.max_cpu_time_s = read("max_cpu_time_s", "max_cpu_time_s");
  o.relaxation.brake_balance_tolerance_w =
      read("brake_balance_tolerance_w", "relaxation.brake_balance_tolerance_w");
  o.relaxation.mgu_k_split_weight_s =
      read("mgu_k_split_weight_s", "relaxation.mgu_k_split_weight_s");
  o.relaxation.control_regularization_s =
      read("control_regularization_s", "relaxation.control_regularization_s");
  // Inputs of maps built while the solver had a far-rising regime search record its weight and
  // gap; the solver no longer makes it, so they are read (and range-checked) and ignored.
  (void)f.optional_number("regime_search_weight_s", Range::closed(0.0, 1.0));
  (void)f.optional_number("regime_search_min_gap_s", Range::closed(0.0, 100.0));
  o.ipopt_options = f.optional_text("ipopt_options").value_or("");
  o.mumps_pivot_order =
      f.engine_whole("mumps_pivot_order", engine::limit_named(table, "mumps_pivot_order"),
                     "mumps_pivot_order", paths);
  f.finish();
  for (auto& p : o.problems(paths.bound_namer())) problems.push_back(std::move(p));
  if (!problems.empty()) throw engine::InputError(problems);
  return o;
}

json lap_setup_to_json(const engine::LapProblem& p) {
  json track = to_json(p.track);
  // The active-aero zones are track data that change the lap only for a car with a Straight
  // Mode under rules with active aero: part of the setup (and of what a map's id hashes) exactly
  // then, so that every other setup keeps its document and id.
  if (p.rules.active_aero && p.car.has_straight_mode && !p.track.straight_mode_zones.empty()) {
    json zones = json::array();
    for (const auto& z : p.track.straight_mode_zones)
      zones.push_back({{"start_m", z.start_m}, {"end_m", z.end_m}});
    track["straight_mode_zones"] = zones;
  }
  json out{{"track", track},
           {"car", to_json(p.car)},
           {"regulations", to_json(p.rules)},
           {"battery_path_bounds", p.variant.battery_path_bounds},
           {"pit", p.variant.pit == engine::PitVariant::kInLap    ? "in-lap"
                   : p.variant.pit == engine::PitVariant::kOutLap ? "out-lap"
                                                                  : "none"},
           {"model",
            {{"fuel_energy", p.model.fuel_energy},
             {"battery_energy", p.model.battery_energy},
             {"per_lap_mgu_k_limits", p.model.per_lap_mgu_k_limits},
             {"brake_balance", p.model.brake_balance}}}};
  if (p.overtake) out["overtake"] = true;  // absent: a lap without Overtake
  return out;
}

engine::LapProblem lap_setup_from_json(const json& doc, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields f(&doc, source, "", problems);
  engine::LapProblem p;
  const json* track = f.member("track");
  const json* car = f.member("car");
  const json* rules = f.member("regulations");
  p.variant.battery_path_bounds = f.boolean("battery_path_bounds");
  p.overtake = f.optional_boolean("overtake").value_or(false);
  const auto pit = f.text("pit");
  if (pit == "in-lap") {
    p.variant.pit = engine::PitVariant::kInLap;
  } else if (pit == "out-lap") {
    p.variant.pit = engine::PitVariant::kOutLap;
  } else if (pit != "none") {
    f.problem("pit", "must be none, in-lap or out-lap", "");
  }
  JsonFields m = f.object("model");
  p.model.fuel_energy = m.boolean("fuel_energy");
  p.model.battery_energy = m.boolean("battery_energy");
  p.model.per_lap_mgu_k_limits = m.boolean("per_lap_mgu_k_limits");
  p.model.brake_balance = m.boolean("brake_balance");
  m.finish();
  f.finish();
  if (track == nullptr || car == nullptr || rules == nullptr) {
    f.problem("", "needs track, car and regulations", "");
  }
  if (!problems.empty()) throw engine::InputError(problems);
  p.track = sampled_track_from_json(*track, source + ": track");
  p.car = car_from_json(*car, source + ": car");
  p.rules = regulations_from_json(*rules, source + ": regulations");
  return p;
}

json lap_summary_to_json(const engine::LapSolution& s) {
  const auto& d = s.diagnostics;
  json out{{"status", engine::to_string(s.status)},
           {"reason", s.reason},
           {"warnings", s.warnings},
           {"energy",
            {{"fuel_mj", s.energy.fuel_j / 1e6},
             {"es_to_k_mj", s.energy.es_to_k_j / 1e6},
             {"k_to_es_mj", s.energy.k_to_es_j / 1e6},
             {"mgu_h_mj", s.energy.mgu_h_j / 1e6},
             {"aux_mj", s.energy.aux_j / 1e6},
             {"battery_delta_mj", s.energy.battery_delta_j / 1e6}}},
           {"diagnostics",
            {{"iterations", d.iterations},
             {"wall_time_s", d.wall_time_s},
             {"ipopt_time_s", d.ipopt_time_s},
             {"evaluation_time_s", d.evaluation_time_s},
             {"variables", d.variables},
             {"constraints", d.constraints},
             {"warm_started", d.warm_started},
             {"max_constraint_violation", d.max_constraint_violation},
             {"complementarity_max_w", d.complementarity_max_w},
             // NaN for the free-fuel lap: no allocation (36) to meet.
             {"fuel_residual_j",
              std::isfinite(d.fuel_residual_j) ? json(d.fuel_residual_j) : json(nullptr)},
             {"battery_residual_j", d.battery_residual_j},
             {"max_grip_usage", d.max_grip_usage}}}};
  out["lap_time_s"] = s.converged() ? json(s.lap_time_s) : json(nullptr);
  if (s.sensitivities.valid) {
    // Without (36) (the free-fuel lap) there is no allocation to differentiate by: null.
    out["sensitivities"] = {{"dt_dfuel_s_per_mj", s.sensitivities.fuel_priced
                                                      ? json(s.sensitivities.dt_dfuel_s_per_j * 1e6)
                                                      : json(nullptr)},
                            {"dt_dbattery_s_per_mj", s.sensitivities.dt_dbattery_s_per_j * 1e6},
                            {"dt_dmass_s_per_kg", s.sensitivities.dt_dmass_s_per_kg}};
  } else {
    out["sensitivities"] = nullptr;
  }
  if (!s.input_problems.empty()) {
    json problems = json::array();
    for (const auto& p : s.input_problems) {
      problems.push_back({{"field", p.field}, {"message", p.message}, {"limit", p.limit}});
    }
    out["input_problems"] = problems;
  }
  return out;
}

}  // namespace pitwall::api
