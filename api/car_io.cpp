#include "api/car_io.hpp"

#include "api/json_fields.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "api/data_dir.hpp"

namespace pitwall::api {
namespace {

using engine::FieldProblem;
using engine::InputError;
using nlohmann::json;

bool looks_like_path(const std::string& s) {
  return s.find('/') != std::string::npos || s.find('\\') != std::string::npos ||
         (s.size() > 5 && s.compare(s.size() - 5, 5, ".json") == 0);
}

std::filesystem::path resolve_file(const std::string& kind, const std::string& name_or_path,
                                   const std::string& field) {
  if (name_or_path.empty()) {
    throw InputError(field, "is empty", "a built-in " + kind + " name or a .json file");
  }
  if (!looks_like_path(name_or_path)) return builtin_file(kind, name_or_path, field);
  std::filesystem::path p = name_or_path;
  // The error_code form: a name the file system refuses (longer than NAME_MAX) is no such file,
  // not a filesystem_error.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec)) {
    throw InputError(field, "no such file '" + name_or_path + "'",
                     "a built-in " + kind + " name or an existing .json file");
  }
  return p;
}

// ---- Cars.

// One row of the engine's car table, by the engine field's name.
const engine::FieldLimit& car_limit(const std::string& field) {
  return engine::limit_named(engine::car_limit_table(), field);
}

// Reads member `key` into car field `field` (engine name), bound for naming its problems.
double car_number(JsonFields& f, const std::string& key, const std::string& field,
                  FieldPaths& paths) {
  return f.engine_number(key, car_limit(field), field, paths);
}

// One envelope half-axis (48)-(50); `q`, `l`, `c` are the paper's names for its terms.
engine::EnvelopeAxis read_axis(JsonFields& parent, const std::string& key, const std::string& q,
                               const std::string& l, const std::string& c, FieldPaths& paths) {
  engine::EnvelopeAxis a;
  JsonFields f = parent.object(key);
  a.quadratic_n_s2_per_m2 =
      car_number(f, q + "_n_s2_per_m2", key + ".quadratic_n_s2_per_m2", paths);
  a.linear_n_s_per_m = car_number(f, l + "_n_s_per_m", key + ".linear_n_s_per_m", paths);
  a.constant_n = car_number(f, c + "_n", key + ".constant_n", paths);
  f.finish();
  return a;
}

json axis_json(const engine::EnvelopeAxis& a, const std::string& q, const std::string& l,
               const std::string& c) {
  return {{q + "_n_s2_per_m2", a.quadratic_n_s2_per_m2},
          {l + "_n_s_per_m", a.linear_n_s_per_m},
          {c + "_n", a.constant_n}};
}

json nullable(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}

}  // namespace

// ---- Cars.

engine::Car car_from_json(const json& doc, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top(&doc, source, "", problems);
  if (!top.valid()) throw InputError(source, "must be a JSON object describing a car");
  FieldPaths paths;
  engine::Car car;
  car.name = top.text("name");
  top.optional_text("description");
  if (const json* p = top.member("provenance"); p != nullptr && !p->is_object()) {
    top.problem("provenance", "must be a JSON object, not " + std::string(p->type_name()),
                "an object (where the car's values came from), or no provenance key");
  }
  for (const auto& [key, value] : {std::pair<const char*, double*>{"mass_car_kg", &car.mass_car_kg},
                                   {"mass_nominal_kg", &car.mass_nominal_kg},
                                   {"fuel_tank_capacity_kg", &car.fuel_tank_capacity_kg},
                                   {"gravity_mps2", &car.gravity_mps2},
                                   {"cd0_kg_per_m", &car.cd0_kg_per_m},
                                   {"cd1_kg", &car.cd1_kg},
                                   {"c_roll", &car.c_roll},
                                   {"c_s", &car.c_s},
                                   {"h_lhv_j_per_kg", &car.h_lhv_j_per_kg},
                                   {"p_aux_w", &car.p_aux_w}}) {
    *value = car_number(top, key, key, paths);
  }

  JsonFields engine = top.object("engine");
  car.eta_e_wg_closed = car_number(engine, "eta_e_wg_closed", "eta_e_wg_closed", paths);
  car.eta_e_wg_open = car_number(engine, "eta_e_wg_open", "eta_e_wg_open", paths);
  car.p_e0_w = car_number(engine, "p_e0_w", "p_e0_w", paths);
  engine.finish();

  // The MGU-H is an object, or null for a car without one (2026 rules).
  const json* h = top.member("mgu_h");
  if (h == nullptr) {
    top.problem("mgu_h", "is missing", "a JSON object, or null for a car without an MGU-H");
  } else if (h->is_null()) {
    car.has_mgu_h = false;
  } else if (!h->is_object()) {
    top.problem("mgu_h", "must be a JSON object or null, not " + std::string(h->type_name()),
                "a JSON object, or null for a car without an MGU-H");
  } else {
    car.has_mgu_h = true;
    JsonFields f = top.object("mgu_h");
    car.eta_h_wg_closed = car_number(f, "eta_h_wg_closed", "eta_h_wg_closed", paths);
    car.eta_h_wg_open = car_number(f, "eta_h_wg_open", "eta_h_wg_open", paths);
    car.alpha_h_per_w = car_number(f, "alpha_per_w", "alpha_h_per_w", paths);
    f.finish();
  }
  if (!car.has_mgu_h) {
    car.eta_h_wg_closed = car.eta_h_wg_open = car.alpha_h_per_w = 0.0;
  }

  JsonFields k = top.object("mgu_k");
  car.mgu_k_power_max_w = car_number(k, "power_max_w", "mgu_k_power_max_w", paths);
  car.alpha_k_per_w = car_number(k, "alpha_per_w", "alpha_k_per_w", paths);
  k.finish();

  JsonFields b = top.object("battery");
  car.alpha_b_per_w = car_number(b, "alpha_per_w", "alpha_b_per_w", paths);
  b.finish();

  JsonFields env = top.object("envelope");
  car.lateral = read_axis(env, "lateral", "c1", "c2", "c3", paths);
  car.traction = read_axis(env, "traction", "d1", "d2", "d3", paths);
  car.braking = read_axis(env, "braking", "d1", "d2", "d3", paths);
  env.finish();

  JsonFields bb = top.object("brake_balance");
  car.k_bb_tot = car_number(bb, "k_bb_tot", "k_bb_tot", paths);
  car.k_bb_fric = car_number(bb, "k_bb_fric", "k_bb_fric", paths);
  bb.finish();

  // Movable wings (2026 B7.1): an object, or null or absent for a car without them.
  if (const json* sm = top.member("straight_mode"); sm != nullptr && !sm->is_null()) {
    JsonFields f = top.object("straight_mode");
    if (!f.valid()) {
      top.problem("straight_mode", "must be a JSON object or null",
                  "{drag_factor, downforce_factor}, or null for a car without movable wings");
    } else {
      car.has_straight_mode = true;
      car.straight_mode.drag_factor =
          car_number(f, "drag_factor", "straight_mode.drag_factor", paths);
      car.straight_mode.downforce_factor =
          car_number(f, "downforce_factor", "straight_mode.downforce_factor", paths);
      f.finish();
    }
  }

  top.finish();
  // The ranges and relations are the engine's (engine/model/car.hpp), named by member.
  for (auto& p : car.problems(paths.namer(source))) problems.push_back(std::move(p));
  if (!problems.empty()) throw InputError(std::move(problems));
  return car;
}

json to_json(const engine::Car& car) {
  json out = {
      {"name", car.name},
      {"mass_car_kg", car.mass_car_kg},
      {"mass_nominal_kg", car.mass_nominal_kg},
      {"fuel_tank_capacity_kg", car.fuel_tank_capacity_kg},
      {"gravity_mps2", car.gravity_mps2},
      {"cd0_kg_per_m", car.cd0_kg_per_m},
      {"cd1_kg", car.cd1_kg},
      {"c_roll", car.c_roll},
      {"c_s", car.c_s},
      {"h_lhv_j_per_kg", car.h_lhv_j_per_kg},
      {"p_aux_w", car.p_aux_w},
      {"engine",
       {{"eta_e_wg_closed", car.eta_e_wg_closed},
        {"eta_e_wg_open", car.eta_e_wg_open},
        {"p_e0_w", car.p_e0_w}}},
      {"mgu_k", {{"power_max_w", car.mgu_k_power_max_w}, {"alpha_per_w", car.alpha_k_per_w}}},
      {"battery", {{"alpha_per_w", car.alpha_b_per_w}}},
      {"envelope",
       {{"lateral", axis_json(car.lateral, "c1", "c2", "c3")},
        {"traction", axis_json(car.traction, "d1", "d2", "d3")},
        {"braking", axis_json(car.braking, "d1", "d2", "d3")}}},
      {"brake_balance", {{"k_bb_tot", car.k_bb_tot}, {"k_bb_fric", car.k_bb_fric}}},
  };
  out["mgu_h"] = car.has_mgu_h ? json{{"eta_h_wg_closed", car.eta_h_wg_closed},
                                      {"eta_h_wg_open", car.eta_h_wg_open},
                                      {"alpha_per_w", car.alpha_h_per_w}}
                               : json(nullptr);
  // Only a car with movable wings has the member: the 2014-21 documents stay as they were.
  if (car.has_straight_mode) {
    out["straight_mode"] = {{"drag_factor", car.straight_mode.drag_factor},
                            {"downforce_factor", car.straight_mode.downforce_factor}};
  }
  return out;
}

json to_json(const engine::Car& car, const json& provenance) {
  json out = to_json(car);
  if (!provenance.is_null()) out["provenance"] = provenance;
  return out;
}

json car_provenance(const json& car_document) {
  if (!car_document.is_object()) return nullptr;
  const auto it = car_document.find("provenance");
  return it != car_document.end() && it->is_object() ? *it : json(nullptr);
}

// ---- Regulations.

engine::Regulations regulations_from_json(const json& doc, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top(&doc, source, "", problems);
  if (!top.valid()) throw InputError(source, "must be a JSON object describing a regulation set");
  FieldPaths paths;
  const auto& table = engine::regulations_limit_table();
  // Member `key` (in `scale` x the SI unit) into field `field`; values in the member's unit.
  const auto read = [&](JsonFields& f, const char* key, const char* field, double scale = 1.0) {
    return f.engine_number(key, engine::limit_named(table, field), field, paths, scale);
  };
  engine::Regulations r;
  r.name = top.text("name");
  top.optional_text("description");
  r.fuel_mass_flow_max_kg_per_s =
      read(top, "fuel_mass_flow_max_kg_per_h", "fuel_mass_flow_max_kg_per_s", 3600.0) / 3600.0;
  r.fuel_energy_flow_max_w =
      read(top, "fuel_energy_flow_max_mj_per_h", "fuel_energy_flow_max_w", 3600.0 / 1e6) * 1e6 /
      3600.0;
  r.mgu_h_allowed = top.boolean("mgu_h_allowed");

  JsonFields k = top.object("mgu_k");
  r.mgu_k_power_max_w = read(k, "power_max_w", "mgu_k_power_max_w");
  if (k.valid()) {
    const std::string at = k.text("limit_measured_at");
    if (at == "dc") {
      r.mgu_k_limit_point = engine::PowerMeasurePoint::kDc;
    } else if (at == "mechanical") {
      r.mgu_k_limit_point = engine::PowerMeasurePoint::kMechanical;
    } else if (!at.empty()) {
      k.problem("limit_measured_at", "is '" + at + "'", "\"mechanical\" or \"dc\"");
    }
  }
  // The deploy taper (required) and the Overtake curve (optional): null, or points (of
  // increasing speed: the engine checks).
  const auto read_taper = [&](const char* key, const char* engine_name, bool required,
                              std::vector<engine::SpeedPowerPoint>& out) {
    const json* taper = k.member(key);
    if (k.valid() && taper == nullptr) {
      if (required) k.problem(key, "is missing", "an array of {v_kph, p_max_w}, or null for none");
      return;
    }
    if (taper == nullptr || taper->is_null()) return;
    if (!taper->is_array() || taper->empty()) {
      k.problem(key, "must be a non-empty array or null",
                "an array of {v_kph, p_max_w}, or null for none");
      return;
    }
    const auto& point_table = engine::deploy_taper_limit_table();
    for (std::size_t i = 0; i < taper->size(); ++i) {
      JsonFields p = k.element(key, i);
      if (!p.valid()) {
        k.problem(std::string(key) + "/" + std::to_string(i), "must be a JSON object",
                  "{v_kph, p_max_w}");
        continue;
      }
      const std::string prefix = engine::deploy_taper_point_field(i, engine_name);
      const double v_kph = p.engine_number("v_kph", engine::limit_named(point_table, "v_mps"),
                                           prefix + "v_mps", paths, 3.6);
      const double p_max = p.engine_number("p_max_w", engine::limit_named(point_table, "p_max_w"),
                                           prefix + "p_max_w", paths);
      p.finish();
      out.push_back({v_kph / 3.6, p_max});
    }
  };
  read_taper("deploy_taper", "mgu_k_deploy_taper", true, r.mgu_k_deploy_taper);
  read_taper("overtake_taper", "mgu_k_overtake_taper", false, r.mgu_k_overtake_taper);
  // The 2026 additions are optional: absent is the 2014-21 rule (none).
  r.mgu_k_full_throttle_harvest_max_w =
      k.optional_engine_number("full_throttle_harvest_max_w",
                               engine::limit_named(table, "mgu_k_full_throttle_harvest_max_w"),
                               "mgu_k_full_throttle_harvest_max_w", paths)
          .value_or(engine::kUnlimited);
  k.finish();

  r.battery_window_j = read(top, "battery_window_j", "battery_window_j");
  r.es_to_k_max_per_lap_j = read(top, "es_to_k_max_per_lap_j", "es_to_k_max_per_lap_j");
  r.k_to_es_max_per_lap_j = read(top, "k_to_es_max_per_lap_j", "k_to_es_max_per_lap_j");
  r.overtake_recharge_bonus_j =
      top.optional_engine_number("overtake_recharge_bonus_j",
                                 engine::limit_named(table, "overtake_recharge_bonus_j"),
                                 "overtake_recharge_bonus_j", paths)
          .value_or(0.0);
  r.active_aero = top.optional_boolean("active_aero").value_or(false);
  r.race_fuel_max_kg = read(top, "race_fuel_max_kg", "race_fuel_max_kg");
  r.minimum_mass_kg = read(top, "minimum_mass_kg", "minimum_mass_kg");
  r.pit_lane_speed_limit_mps =
      read(top, "pit_lane_speed_limit_kph", "pit_lane_speed_limit_mps", 3.6) / 3.6;
  // The lap-time map grids of the rules' era (map_grids_of): a product default, not a rule, so
  // engine::Regulations has no place for it and it is not part of a map's identity.
  if (const json* g = top.member("map_grids"); g != nullptr) {
    JsonFields grids = top.object("map_grids");
    if (grids.valid()) {
      for (const char* key : {"nominal", "pit"}) {
        if (const auto name = grids.optional_text(key); name && name->empty()) {
          grids.problem(key, "is empty", "a built-in grid name (data/grids) or a grid file");
        }
      }
      grids.finish();
    }
  }
  top.finish();
  // The ranges and relations are the engine's (engine/model/regulations.hpp), named by member.
  for (auto& p : r.problems(paths.namer(source))) problems.push_back(std::move(p));
  if (!problems.empty()) throw InputError(std::move(problems));
  return r;
}

MapGridNames map_grids_of(const json& regulations_document) {
  MapGridNames names;
  const auto it = regulations_document.find("map_grids");
  if (it == regulations_document.end() || !it->is_object()) return names;
  if (const auto n = it->find("nominal"); n != it->end() && n->is_string()) names.nominal = *n;
  if (const auto n = it->find("pit"); n != it->end() && n->is_string()) names.pit = *n;
  return names;
}

MapGridNames map_grids_of(const std::string& name_or_path, const std::string& field) {
  const auto path = regulations_file(name_or_path, field);
  const json doc = read_json_file(path, field);
  regulations_from_json(doc, path.string());
  return map_grids_of(doc);
}

json to_json(const engine::Regulations& r) {
  const auto taper_json = [](const std::vector<engine::SpeedPowerPoint>& points) {
    json taper = nullptr;
    if (!points.empty()) {
      taper = json::array();
      for (const auto& p : points)
        taper.push_back({{"v_kph", p.v_mps * 3.6}, {"p_max_w", p.p_max_w}});
    }
    return taper;
  };
  const json taper = taper_json(r.mgu_k_deploy_taper);
  json out = {
      {"name", r.name},
      {"fuel_mass_flow_max_kg_per_h", nullable(r.fuel_mass_flow_max_kg_per_s * 3600.0)},
      {"fuel_energy_flow_max_mj_per_h", nullable(r.fuel_energy_flow_max_w * 3600.0 / 1e6)},
      {"mgu_h_allowed", r.mgu_h_allowed},
      {"mgu_k",
       {{"power_max_w", nullable(r.mgu_k_power_max_w)},
        {"limit_measured_at",
         r.mgu_k_limit_point == engine::PowerMeasurePoint::kDc ? "dc" : "mechanical"},
        {"deploy_taper", taper}}},
      {"battery_window_j", r.battery_window_j},
      {"es_to_k_max_per_lap_j", nullable(r.es_to_k_max_per_lap_j)},
      {"k_to_es_max_per_lap_j", nullable(r.k_to_es_max_per_lap_j)},
      {"race_fuel_max_kg", nullable(r.race_fuel_max_kg)},
      {"minimum_mass_kg", r.minimum_mass_kg},
      {"pit_lane_speed_limit_kph", r.pit_lane_speed_limit_mps * 3.6},
  };
  // The 2026 members only where set, so that a 2014-21 set's document (and its hash) stays
  // as it was.
  if (!r.mgu_k_overtake_taper.empty())
    out["mgu_k"]["overtake_taper"] = taper_json(r.mgu_k_overtake_taper);
  if (std::isfinite(r.mgu_k_full_throttle_harvest_max_w))
    out["mgu_k"]["full_throttle_harvest_max_w"] = r.mgu_k_full_throttle_harvest_max_w;
  if (r.overtake_recharge_bonus_j != 0.0)
    out["overtake_recharge_bonus_j"] = r.overtake_recharge_bonus_j;
  if (r.active_aero) out["active_aero"] = true;
  return out;
}

// ---- Limits of the documents' members.

std::vector<LimitedMember> car_limited_members() {
  const std::pair<const char*, const char*> members[] = {
      {"/mass_car_kg", "mass_car_kg"},
      {"/mass_nominal_kg", "mass_nominal_kg"},
      {"/fuel_tank_capacity_kg", "fuel_tank_capacity_kg"},
      {"/gravity_mps2", "gravity_mps2"},
      {"/cd0_kg_per_m", "cd0_kg_per_m"},
      {"/cd1_kg", "cd1_kg"},
      {"/c_roll", "c_roll"},
      {"/c_s", "c_s"},
      {"/h_lhv_j_per_kg", "h_lhv_j_per_kg"},
      {"/p_aux_w", "p_aux_w"},
      {"/engine/eta_e_wg_closed", "eta_e_wg_closed"},
      {"/engine/eta_e_wg_open", "eta_e_wg_open"},
      {"/engine/p_e0_w", "p_e0_w"},
      {"/mgu_h/eta_h_wg_closed", "eta_h_wg_closed"},
      {"/mgu_h/eta_h_wg_open", "eta_h_wg_open"},
      {"/mgu_h/alpha_per_w", "alpha_h_per_w"},
      {"/mgu_k/power_max_w", "mgu_k_power_max_w"},
      {"/mgu_k/alpha_per_w", "alpha_k_per_w"},
      {"/battery/alpha_per_w", "alpha_b_per_w"},
      {"/envelope/lateral/c1_n_s2_per_m2", "lateral.quadratic_n_s2_per_m2"},
      {"/envelope/lateral/c2_n_s_per_m", "lateral.linear_n_s_per_m"},
      {"/envelope/lateral/c3_n", "lateral.constant_n"},
      {"/envelope/traction/d1_n_s2_per_m2", "traction.quadratic_n_s2_per_m2"},
      {"/envelope/traction/d2_n_s_per_m", "traction.linear_n_s_per_m"},
      {"/envelope/traction/d3_n", "traction.constant_n"},
      {"/envelope/braking/d1_n_s2_per_m2", "braking.quadratic_n_s2_per_m2"},
      {"/envelope/braking/d2_n_s_per_m", "braking.linear_n_s_per_m"},
      {"/envelope/braking/d3_n", "braking.constant_n"},
      {"/brake_balance/k_bb_tot", "k_bb_tot"},
      {"/brake_balance/k_bb_fric", "k_bb_fric"},
      {"/straight_mode/drag_factor", "straight_mode.drag_factor"},
      {"/straight_mode/downforce_factor", "straight_mode.downforce_factor"},
  };
  std::vector<LimitedMember> out;
  for (const auto& [pointer, field] : members) out.push_back({pointer, car_limit(field), 1.0});
  return out;
}

std::vector<LimitedMember> regulations_limited_members() {
  const auto& table = engine::regulations_limit_table();
  const auto& point = engine::deploy_taper_limit_table();
  return {
      {"/fuel_mass_flow_max_kg_per_h", engine::limit_named(table, "fuel_mass_flow_max_kg_per_s"),
       3600.0},
      {"/fuel_energy_flow_max_mj_per_h", engine::limit_named(table, "fuel_energy_flow_max_w"),
       3600.0 / 1e6},
      {"/mgu_k/power_max_w", engine::limit_named(table, "mgu_k_power_max_w"), 1.0},
      {"/mgu_k/deploy_taper/*/v_kph", engine::limit_named(point, "v_mps"), 3.6},
      {"/mgu_k/deploy_taper/*/p_max_w", engine::limit_named(point, "p_max_w"), 1.0},
      {"/mgu_k/overtake_taper/*/v_kph", engine::limit_named(point, "v_mps"), 3.6},
      {"/mgu_k/overtake_taper/*/p_max_w", engine::limit_named(point, "p_max_w"), 1.0},
      {"/mgu_k/full_throttle_harvest_max_w",
       engine::limit_named(table, "mgu_k_full_throttle_harvest_max_w"), 1.0},
      {"/overtake_recharge_bonus_j", engine::limit_named(table, "overtake_recharge_bonus_j"), 1.0},
      {"/battery_window_j", engine::limit_named(table, "battery_window_j"), 1.0},
      {"/es_to_k_max_per_lap_j", engine::limit_named(table, "es_to_k_max_per_lap_j"), 1.0},
      {"/k_to_es_max_per_lap_j", engine::limit_named(table, "k_to_es_max_per_lap_j"), 1.0},
      {"/race_fuel_max_kg", engine::limit_named(table, "race_fuel_max_kg"), 1.0},
      {"/minimum_mass_kg", engine::limit_named(table, "minimum_mass_kg"), 1.0},
      {"/pit_lane_speed_limit_kph", engine::limit_named(table, "pit_lane_speed_limit_mps"), 3.6},
  };
}

std::filesystem::path car_file(const std::string& name_or_path, const std::string& field) {
  return resolve_file("cars", name_or_path, field);
}

std::filesystem::path regulations_file(const std::string& name_or_path, const std::string& field) {
  return resolve_file("regulations", name_or_path, field);
}

engine::Car resolve_car(const std::string& name_or_path, const std::string& field) {
  const auto path = car_file(name_or_path, field);
  return car_from_json(read_json_file(path, field), path.string());
}

engine::Regulations resolve_regulations(const std::string& name_or_path, const std::string& field) {
  const auto path = regulations_file(name_or_path, field);
  return regulations_from_json(read_json_file(path, field), path.string());
}

void check_car_against_regulations(const engine::Car& car, const std::string& car_source,
                                   const engine::Regulations& rules,
                                   const std::string& rules_source) {
  std::vector<FieldProblem> problems;
  if (car.mass_car_kg < rules.minimum_mass_kg) {
    problems.push_back(
        {car_source + ": mass_car_kg",
         "is " + fmt::format("{:.6g}", car.mass_car_kg) +
             " kg, below the minimum mass of regulations '" + rules.name + "' (" + rules_source +
             ": minimum_mass_kg = " + fmt::format("{:.6g}", rules.minimum_mass_kg) + " kg)",
         ">= " + fmt::format("{:.6g}", rules.minimum_mass_kg) + " kg"});
  }
  if (car.has_mgu_h && !rules.mgu_h_allowed) {
    // The engine would switch it off (the effective car); racing it is against the rules.
    problems.push_back({car_source + ": mgu_h",
                        "is an MGU-H, which regulations '" + rules.name + "' do not allow (" +
                            rules_source +
                            ": mgu_h_allowed = false; 2026: no MGU-H in the power unit, C5)",
                        "null (no MGU-H) under these regulations"});
  }
  if (rules.active_aero && !car.has_straight_mode) {
    problems.push_back(
        {car_source + ": straight_mode",
         "is missing: regulations '" + rules.name + "' (" + rules_source +
             ": active_aero = true) have the wings move between Corner and Straight Mode "
             "(B7.1, C3.10.10), and the car has no Straight-Mode drag and downforce",
         "{drag_factor, downforce_factor} under these regulations"});
  }
  if (!rules.active_aero && car.has_straight_mode) {
    // Without active aero the bodywork is fixed but for DRS (2014-21 Art. 3.18), which the
    // model does not have: the car's Straight Mode is no part of these rules.
    problems.push_back({car_source + ": straight_mode",
                        "is a Straight Mode (movable front and rear wings), which regulations '" +
                            rules.name + "' do not allow (" + rules_source +
                            ": active_aero = false; only DRS moves, 2014-21 Art. 3.18)",
                        "absent or null (no movable wings) under these regulations"});
  }
  const double p_f_max = engine::fuel_power_max_w(rules, car.h_lhv_j_per_kg);
  const double eta = std::max(car.eta_e_wg_closed, car.eta_e_wg_open);
  if (std::isfinite(p_f_max) && eta * p_f_max <= car.p_e0_w) {
    problems.push_back(
        {car_source + ": engine/p_e0_w",
         "is " + fmt::format("{:.6g}", car.p_e0_w) +
             " W, so the engine makes no power at the fuel "
             "limit of regulations '" +
             rules.name + "' (" + rules_source + ", " + fmt::format("{:.6g}", p_f_max) +
             " W of fuel power)",
         "p_e0_w < eta_e x P_f,max = " + fmt::format("{:.6g}", eta * p_f_max) + " W"});
  }
  if (!problems.empty()) throw InputError(std::move(problems));
}

}  // namespace pitwall::api
