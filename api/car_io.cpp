#include "api/car_io.hpp"

#include <fmt/format.h>

#include "api/json_fields.hpp"

#include <algorithm>
#include <fstream>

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
  const std::filesystem::path p = name_or_path;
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

// One envelope half-axis (48)-(50); `q`, `l`, `c` are the paper's names for its terms.
engine::EnvelopeAxis read_axis(JsonFields& parent, const std::string& key, const std::string& q,
                               const std::string& l, const std::string& c) {
  engine::EnvelopeAxis a;
  JsonFields f = parent.object(key);
  a.quadratic_n_s2_per_m2 = f.number(q + "_n_s2_per_m2", Range::closed(0.0, 100.0));
  a.linear_n_s_per_m = f.number(l + "_n_s_per_m", Range::closed(-1e4, 1e4));
  a.constant_n = f.number(c + "_n", Range::positive(1e6));
  f.finish();
  // The half-axis must stay positive at every speed: with c3 > 0 and c1 >= 0 a negative
  // linear term is allowed only while the quadratic has no positive root.
  if (f.valid() && std::isfinite(a.linear_n_s_per_m) && a.linear_n_s_per_m < 0.0 &&
      std::isfinite(a.quadratic_n_s2_per_m2) && std::isfinite(a.constant_n) &&
      a.linear_n_s_per_m * a.linear_n_s_per_m >= 4.0 * a.quadratic_n_s2_per_m2 * a.constant_n) {
    f.problem(l + "_n_s_per_m",
              "is " + fmt::format("{:.6g}", a.linear_n_s_per_m) +
                  ": the half-axis would reach zero at some speed",
              l + "^2 < 4 " + q + " " + c + " when " + l + " < 0");
  }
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
  engine::Car car;
  car.name = top.text("name");
  top.optional_text("description");
  if (const json* p = top.member("provenance"); p != nullptr && !p->is_object()) {
    top.problem("provenance", "must be a JSON object, not " + std::string(p->type_name()),
                "an object (where the car's values came from), or no provenance key");
  }
  car.mass_car_kg = top.number("mass_car_kg", Range::positive(5000.0));
  car.mass_nominal_kg = top.number("mass_nominal_kg", Range::positive(10000.0));
  car.fuel_tank_capacity_kg = top.number("fuel_tank_capacity_kg", Range::non_negative(500.0));
  car.gravity_mps2 = top.number("gravity_mps2", Range::closed(9.7, 9.9));
  car.cd0_kg_per_m = top.number("cd0_kg_per_m", Range::positive(10.0));
  car.cd1_kg = top.number("cd1_kg", Range::non_negative(1000.0));
  car.c_roll = top.number("c_roll", Range::non_negative(0.1));
  car.c_s = top.number("c_s", Range::positive(1.0));
  car.h_lhv_j_per_kg = top.number("h_lhv_j_per_kg", Range::positive(150e6));
  car.p_aux_w = top.number("p_aux_w", Range::non_negative(50e3));

  JsonFields engine = top.object("engine");
  const Range efficiency{0.0, 1.0, false, true};
  car.eta_e_wg_closed = engine.number("eta_e_wg_closed", efficiency);
  car.eta_e_wg_open = engine.number("eta_e_wg_open", efficiency);
  car.p_e0_w = engine.number("p_e0_w", Range::non_negative(1e6));
  engine.finish();
  if (car.eta_e_wg_closed == 0.0 && car.eta_e_wg_open == 0.0) {
    engine.problem("", "both efficiencies are 0, so the engine makes no power",
                   "eta_e > 0 for at least one waste-gate position");
  }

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
    JsonFields f(h, source, "mgu_h", problems);
    const Range generating{-1.0, 0.0, true, false};
    car.eta_h_wg_closed = f.number("eta_h_wg_closed", generating);
    car.eta_h_wg_open = f.number("eta_h_wg_open", generating);
    car.alpha_h_per_w = f.number("alpha_per_w", Range::non_negative(1e-5));
    f.finish();
    // Engine and MGU-H together cannot turn more than the fuel power into work.
    const std::pair<const char*, std::pair<double, double>> positions[] = {
        {"eta_h_wg_closed", {car.eta_e_wg_closed, car.eta_h_wg_closed}},
        {"eta_h_wg_open", {car.eta_e_wg_open, car.eta_h_wg_open}}};
    for (const auto& [key, etas] : positions) {
      const double total = etas.first - etas.second;
      if (std::isfinite(total) && total >= 1.0) {
        f.problem(
            key,
            "eta_e + |eta_h| is " + fmt::format("{:.6g}", total) + ", more than all the fuel power",
            "eta_e + |eta_h| < 1");
      }
    }
  }
  if (!car.has_mgu_h) {
    car.eta_h_wg_closed = car.eta_h_wg_open = car.alpha_h_per_w = 0.0;
  }

  JsonFields k = top.object("mgu_k");
  car.mgu_k_power_max_w = k.number("power_max_w", Range::non_negative(2e6));
  car.alpha_k_per_w = k.number("alpha_per_w", Range::non_negative(1e-5));
  k.finish();
  if (car.alpha_k_per_w * car.mgu_k_power_max_w >= 0.5) {
    // Past |P| = 1 / (2 alpha) the harvest of (31) shrinks as shaft power grows.
    k.problem("alpha_per_w",
              "alpha_per_w x power_max_w is " +
                  fmt::format("{:.6g}", car.alpha_k_per_w * car.mgu_k_power_max_w) +
                  ": losses would grow faster than power within the machine's range",
              "alpha_per_w x power_max_w < 0.5");
  }

  JsonFields b = top.object("battery");
  car.alpha_b_per_w = b.number("alpha_per_w", Range::non_negative(1e-5));
  b.finish();

  JsonFields env = top.object("envelope");
  car.lateral = read_axis(env, "lateral", "c1", "c2", "c3");
  car.traction = read_axis(env, "traction", "d1", "d2", "d3");
  car.braking = read_axis(env, "braking", "d1", "d2", "d3");
  env.finish();

  JsonFields bb = top.object("brake_balance");
  car.k_bb_tot = bb.number("k_bb_tot", Range::positive(10.0));
  car.k_bb_fric = bb.number("k_bb_fric", Range::positive(10.0));
  bb.finish();
  if (car.k_bb_tot * car.k_bb_fric > 1.0) {
    // With (52) and (55), k_tot k_fric > 1 caps friction braking at k_fric |P_k| /
    // (k_tot k_fric - 1): a few times the MGU-K power, and none without harvesting.
    bb.problem("k_bb_fric",
               "k_bb_tot x k_bb_fric is " + fmt::format("{:.6g}", car.k_bb_tot * car.k_bb_fric) +
                   ": the brake balance (51), (55) would cap friction braking at a few times "
                   "the MGU-K power",
               "k_bb_tot x k_bb_fric <= 1");
  }

  top.finish();
  if (std::isfinite(car.mass_car_kg) && std::isfinite(car.mass_nominal_kg) &&
      (car.mass_nominal_kg < 0.5 * car.mass_car_kg ||
       car.mass_nominal_kg > 2.0 * car.mass_car_kg)) {
    top.problem("mass_nominal_kg",
                "is " + fmt::format("{:.6g}", car.mass_nominal_kg) +
                    " kg, far from the car's mass of " + fmt::format("{:.6g}", car.mass_car_kg) +
                    " kg",
                "0.5 x mass_car_kg <= mass_nominal_kg <= 2 x mass_car_kg");
  }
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
  engine::Regulations r;
  r.name = top.text("name");
  top.optional_text("description");
  const double mass_flow_kg_per_h =
      top.number_or_null("fuel_mass_flow_max_kg_per_h", Range::positive(1000.0));
  r.fuel_mass_flow_max_kg_per_s = mass_flow_kg_per_h / 3600.0;
  const double energy_flow_mj_per_h =
      top.number_or_null("fuel_energy_flow_max_mj_per_h", Range::positive(1e5));
  r.fuel_energy_flow_max_w = energy_flow_mj_per_h * 1e6 / 3600.0;
  if (std::isinf(mass_flow_kg_per_h) && std::isinf(energy_flow_mj_per_h)) {
    top.problem("fuel_mass_flow_max_kg_per_h",
                "and fuel_energy_flow_max_mj_per_h are both null: engine power would be unbounded",
                "at least one fuel-flow limit");
  }
  r.mgu_h_allowed = top.boolean("mgu_h_allowed");

  JsonFields k = top.object("mgu_k");
  r.mgu_k_power_max_w = k.number_or_null("power_max_w", Range::non_negative(2e6));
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
  // The deploy taper: null, or points of increasing speed.
  if (const json* taper = k.member("deploy_taper"); k.valid() && taper == nullptr) {
    k.problem("deploy_taper", "is missing", "an array of {v_kph, p_max_w}, or null for none");
  } else if (taper != nullptr && !taper->is_null()) {
    if (!taper->is_array() || taper->empty()) {
      k.problem("deploy_taper", "must be a non-empty array or null",
                "an array of {v_kph, p_max_w}, or null for none");
    } else {
      for (std::size_t i = 0; i < taper->size(); ++i) {
        JsonFields p(&(*taper)[i], source, "mgu_k/deploy_taper[" + std::to_string(i) + "]",
                     problems);
        if (!p.valid()) {
          k.problem("deploy_taper[" + std::to_string(i) + "]", "must be a JSON object",
                    "{v_kph, p_max_w}");
          continue;
        }
        const double v_kph = p.number("v_kph", Range::positive(500.0));
        const double p_max = p.number("p_max_w", Range::non_negative(2e6));
        p.finish();
        const engine::SpeedPowerPoint point{v_kph / 3.6, p_max};
        if (!r.mgu_k_deploy_taper.empty() && std::isfinite(point.v_mps) &&
            !(point.v_mps > r.mgu_k_deploy_taper.back().v_mps)) {
          p.problem("v_kph",
                    "is " + fmt::format("{:.6g}", v_kph) + ", not above the previous point's speed",
                    "increasing v_kph");
        }
        r.mgu_k_deploy_taper.push_back(point);
      }
    }
  }
  k.finish();

  r.battery_window_j = top.number("battery_window_j", Range::positive(100e6));
  r.es_to_k_max_per_lap_j = top.number_or_null("es_to_k_max_per_lap_j", Range::non_negative(100e6));
  r.k_to_es_max_per_lap_j = top.number_or_null("k_to_es_max_per_lap_j", Range::non_negative(100e6));
  r.race_fuel_max_kg = top.number_or_null("race_fuel_max_kg", Range::positive(500.0));
  r.minimum_mass_kg = top.number("minimum_mass_kg", Range::positive(5000.0));
  r.pit_lane_speed_limit_mps = top.number("pit_lane_speed_limit_kph", Range::positive(400.0)) / 3.6;
  top.finish();
  if (!problems.empty()) throw InputError(std::move(problems));
  return r;
}

json to_json(const engine::Regulations& r) {
  json taper = nullptr;
  if (!r.mgu_k_deploy_taper.empty()) {
    taper = json::array();
    for (const auto& p : r.mgu_k_deploy_taper) {
      taper.push_back({{"v_kph", p.v_mps * 3.6}, {"p_max_w", p.p_max_w}});
    }
  }
  return {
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
