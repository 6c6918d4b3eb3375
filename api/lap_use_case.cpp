#include "api/lap_use_case.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "api/car_io.hpp"
#include "api/track_io.hpp"
#include "engine/model/error.hpp"
#include "engine/qss/qss.hpp"

namespace pitwall::api {
namespace {

using engine::FieldProblem;
using engine::InputError;
using nlohmann::json;

constexpr double kMjPerJ = 1e-6;
constexpr double kKphPerMps = 3.6;

std::string fmt(double x, const char* spec = "%.6g") {
  char buf[48];
  std::snprintf(buf, sizeof buf, spec, x);
  return buf;
}

struct Inputs {
  engine::Car car;
  std::string car_source;
  engine::Regulations rules;
  std::string rules_source;
  double mass_kg = 0.0;
  std::string mass_note;
};

Inputs load_inputs(const LapRequest& req) {
  std::vector<FieldProblem> problems;
  if (req.track.empty())
    problems.push_back({req.fields.track, "is required", "a track name or file"});
  if (req.method != "qss") {
    problems.push_back({req.fields.method, "unknown method '" + req.method + "'", "qss"});
  }
  const Range step{kStepMinM, kStepMaxM, false, false};
  if (!(std::isfinite(req.step_m) && step.contains(req.step_m))) {
    problems.push_back({req.fields.step_m, "is " + fmt(req.step_m) + " m", step.text("step_m")});
  }
  if (!problems.empty()) throw InputError(std::move(problems));

  Inputs in;
  if (req.car_inline) {
    in.car = *req.car_inline;
    in.car_source = req.fields.car;
  } else {
    const auto path = car_file(req.car, req.fields.car);
    in.car_source = path.string();
    in.car = car_from_json(read_json_file(path, req.fields.car), in.car_source);
  }
  if (req.regulations_inline) {
    in.rules = *req.regulations_inline;
    in.rules_source = req.fields.regulations;
  } else {
    const auto path = regulations_file(req.regulations, req.fields.regulations);
    in.rules_source = path.string();
    in.rules = regulations_from_json(read_json_file(path, req.fields.regulations), in.rules_source);
  }
  check_car_against_regulations(in.car, in.car_source, in.rules, in.rules_source);

  const double fuel_max_kg = std::min(in.rules.race_fuel_max_kg, in.car.fuel_tank_capacity_kg);
  if (req.mass_kg) {
    const Range mass{in.car.mass_car_kg, in.car.mass_car_kg + in.car.fuel_tank_capacity_kg, false,
                     false};
    if (!(std::isfinite(*req.mass_kg) && mass.contains(*req.mass_kg))) {
      throw InputError(req.fields.mass_kg,
                       "is " + fmt(*req.mass_kg) + " kg; car '" + in.car.name + "' weighs " +
                           fmt(in.car.mass_car_kg) + " kg empty and holds " +
                           fmt(in.car.fuel_tank_capacity_kg) + " kg of fuel",
                       mass.text("mass_kg"));
    }
    in.mass_kg = *req.mass_kg;
    in.mass_note = "mass " + fmt(in.mass_kg) + " kg as requested";
  } else {
    in.mass_kg = in.car.mass_car_kg + 0.5 * fuel_max_kg;
    in.mass_note =
        "mass " + fmt(in.mass_kg) + " kg = car " + fmt(in.car.mass_car_kg) + " kg + half of " +
        fmt(fuel_max_kg) + " kg of fuel (" +
        (in.rules.race_fuel_max_kg <= in.car.fuel_tank_capacity_kg ? "race fuel allowance"
                                                                   : "tank capacity") +
        ")";
  }
  return in;
}

void note_limit(std::vector<std::string>& notes, const std::string& what, double used_j,
                double limit_j) {
  if (std::isfinite(limit_j) && used_j > limit_j) {
    notes.push_back("unlimited-energy QSS: " + what + " " + fmt(used_j * kMjPerJ, "%.2f") +
                    " MJ exceeds the per-lap limit of " + fmt(limit_j * kMjPerJ, "%.2f") + " MJ");
  }
}

}  // namespace

Report run_lap(const LapRequest& req) {
  const Inputs in = load_inputs(req);
  const engine::Track track = resolve_track(req.track, req.step_m, req.fields.track);
  engine::QssOptions options;
  options.mass_kg = in.mass_kg;
  const engine::QssResult r = engine::simulate_qss(track, in.car, in.rules, options);

  std::vector<std::string> notes{in.mass_note};
  for (const auto& n : r.notes) notes.push_back(n);
  note_limit(notes, "store -> MGU-K", r.es_to_k_j, in.rules.es_to_k_max_per_lap_j);
  note_limit(notes, "MGU-K -> store", r.k_to_es_j, in.rules.k_to_es_max_per_lap_j);
  if (std::abs(r.battery_delta_j) > in.rules.battery_window_j) {
    notes.push_back("unlimited-energy QSS: the store's net change of " +
                    fmt(r.battery_delta_j * kMjPerJ, "%.2f") + " MJ exceeds its " +
                    fmt(in.rules.battery_window_j * kMjPerJ, "%.2f") + " MJ window");
  }

  const double fuel_kg = r.fuel_j / in.car.h_lhv_j_per_kg;
  json corners = json::array();
  Table corner_table{"corners", {"corner", "s_m", "v_kph", "v_mps"}, {}};
  double min_corner = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < r.apexes.size(); ++i) {
    const auto& a = r.apexes[i];
    corners.push_back(
        {{"number", i + 1}, {"s_m", a.s_m}, {"v_mps", a.v_mps}, {"v_kph", a.v_mps * kKphPerMps}});
    corner_table.rows.push_back({json(i + 1), a.s_m, a.v_mps * kKphPerMps, a.v_mps});
    min_corner = std::min(min_corner, a.v_mps);
  }

  Report report;
  auto& d = report.document;
  d["method"] = req.method;
  d["track"] = {{"name", track.name},
                {"length_m", track.length_m},
                {"step_m", track.step_m},
                {"samples", track.size()}};
  d["car"] = in.car.name;
  d["regulations"] = in.rules.name;
  d["mass_kg"] = in.mass_kg;
  d["lap_time_s"] = r.lap_time_s;
  d["top_speed_mps"] = r.top_speed_mps;
  d["top_speed_kph"] = r.top_speed_mps * kKphPerMps;
  d["average_speed_kph"] = track.length_m / r.lap_time_s * kKphPerMps;
  d["fuel_mj"] = r.fuel_j * kMjPerJ;
  d["fuel_kg"] = fuel_kg;
  d["es_to_k_mj"] = r.es_to_k_j * kMjPerJ;
  d["k_to_es_mj"] = r.k_to_es_j * kMjPerJ;
  d["mgu_h_mj"] = r.mgu_h_j * kMjPerJ;
  d["battery_delta_mj"] = r.battery_delta_j * kMjPerJ;
  d["limits"] = {{"fuel_power_max_w", r.fuel_power_max_w},
                 {"engine_power_max_w", r.engine_power_max_w},
                 {"mgu_k_harvest_max_w", r.mgu_k_harvest_max_w},
                 {"r_wg", r.r_wg}};
  d["corners"] = corners;
  d["trajectory"] = {{"s_m", track.s_m},        {"v_mps", r.v_mps}, {"t_s", r.t_s},
                     {"p_f_w", r.p_f_w},        {"p_k_w", r.p_k_w}, {"p_h_w", r.p_h_w},
                     {"p_brake_w", r.p_brake_w}};
  d["notes"] = notes;

  Table summary{"summary: " + track.name + ", " + in.car.name + ", " + in.rules.name + " (" +
                    req.method + ")",
                {"quantity", "value"},
                {}};
  auto row = [&](const std::string& name, const json& value) {
    summary.rows.push_back({name, value});
  };
  row("lap_time_s", r.lap_time_s);
  row("top_speed_kph", r.top_speed_mps * kKphPerMps);
  row("min_corner_speed_kph",
      std::isfinite(min_corner) ? json(min_corner * kKphPerMps) : json(nullptr));
  row("average_speed_kph", track.length_m / r.lap_time_s * kKphPerMps);
  row("mass_kg", in.mass_kg);
  row("fuel_kg", fuel_kg);
  row("fuel_mj", r.fuel_j * kMjPerJ);
  row("es_to_k_mj", r.es_to_k_j * kMjPerJ);
  row("k_to_es_mj", r.k_to_es_j * kMjPerJ);
  row("mgu_h_mj", r.mgu_h_j * kMjPerJ);
  row("battery_delta_mj", r.battery_delta_j * kMjPerJ);
  row("track_length_m", track.length_m);
  report.tables.push_back(std::move(summary));
  report.tables.push_back(std::move(corner_table));
  if (req.trajectory_table) {
    Table t{"trajectory", {"s_m", "v_kph", "t_s", "p_f_w", "p_k_w", "p_h_w", "p_brake_w"}, {}};
    for (std::size_t i = 0; i < track.size(); ++i) {
      t.rows.push_back({track.s_m[i], r.v_mps[i] * kKphPerMps, r.t_s[i], r.p_f_w[i], r.p_k_w[i],
                        r.p_h_w[i], r.p_brake_w[i]});
    }
    report.tables.push_back(std::move(t));
  }
  report.notes = notes;
  return report;
}

LapRequest lap_request_from_json(const json& body, const std::string& source) {
  std::vector<FieldProblem> problems;
  JsonFields top(&body, source, "", problems);
  if (!top.valid()) throw InputError(source, "must be a JSON object (a lap request)");
  LapRequest req;
  req.fields = {top.field("track"),  top.field("car"),    top.field("regulations"),
                top.field("method"), top.field("step_m"), top.field("mass_kg")};
  req.track = top.text("track");
  // A name, a file, or the whole document inline.
  auto named_or_inline = [&](const std::string& key, std::string& name, auto parse) {
    const json* m = top.member(key);
    if (m == nullptr) return;
    if (m->is_string() && !m->get<std::string>().empty()) {
      name = m->get<std::string>();
    } else if (m->is_object()) {
      try {
        parse(*m, top.field(key));
      } catch (const InputError& e) {
        problems.insert(problems.end(), e.problems().begin(), e.problems().end());
      }
    } else {
      top.problem(key, "must be a name or a JSON object", "a non-empty string or an object");
    }
  };
  named_or_inline("car", req.car, [&](const json& doc, const std::string& where) {
    req.car_inline = car_from_json(doc, where);
  });
  named_or_inline("regulations", req.regulations, [&](const json& doc, const std::string& where) {
    req.regulations_inline = regulations_from_json(doc, where);
  });
  if (auto m = top.optional_text("method")) req.method = *m;
  if (auto s = top.optional_number("step_m", Range::closed(kStepMinM, kStepMaxM))) req.step_m = *s;
  if (const json* m = top.member("mass_kg"); m != nullptr && !m->is_null()) {
    req.mass_kg = top.optional_number("mass_kg", Range::positive(5000.0));
  }
  if (auto t = top.optional_boolean("trajectory_table")) req.trajectory_table = *t;
  top.finish();
  if (!problems.empty()) throw InputError(std::move(problems));
  return req;
}

}  // namespace pitwall::api
