#include "api/lap_use_case.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "api/car_io.hpp"
#include "api/json_fields.hpp"
#include "api/lap_json.hpp"
#include "api/track_io.hpp"
#include "engine/analysis/lap_analysis.hpp"
#include "engine/lap/lap_solver.hpp"
#include "engine/model/error.hpp"
#include "engine/qss/qss.hpp"

namespace pitwall::api {
namespace {

using engine::FieldProblem;
using engine::InputError;
using nlohmann::json;

constexpr double kMjPerJ = 1e-6;
constexpr double kKphPerMps = 3.6;
constexpr double kKwPerW = 1e-3;

// ---- Inputs shared by both methods.

struct Inputs {
  engine::Car car;
  std::string car_source;
  engine::Regulations rules;
  std::string rules_source;
};

Inputs load_inputs(const LapRequest& req) {
  std::vector<FieldProblem> problems;
  if (req.track.empty())
    problems.push_back({req.fields.track, "is required", "a track name or file"});
  if (req.method != "qss" && req.method != "nlp") {
    problems.push_back({req.fields.method, "unknown method '" + req.method + "'", "nlp | qss"});
  }
  const Range step{kStepMinM, kStepMaxM, false, false};
  if (!(std::isfinite(req.step_m) && step.contains(req.step_m))) {
    problems.push_back(
        {req.fields.step_m, "is " + fmt::format("{:.6g}", req.step_m) + " m", step.text("step_m")});
  }
  if (req.laps && (*req.laps < 1 || *req.laps > kLapsMax)) {
    problems.push_back({req.fields.laps, "is " + std::to_string(*req.laps),
                        "1 <= laps <= " + std::to_string(kLapsMax)});
  }
  if (req.time_limit_s) {
    const Range r{0.0, kTimeLimitMaxS, true, false};
    if (!(std::isfinite(*req.time_limit_s) && r.contains(*req.time_limit_s)))
      problems.push_back({req.fields.time_limit_s,
                          "is " + fmt::format("{:.6g}", *req.time_limit_s) + " s",
                          r.text("time_limit_s")});
  }
  if (req.method == "qss") {
    // The QSS lap has full power and unlimited energy: energy parameters do not apply.
    auto nlp_only = [&](bool given, const std::string& field) {
      if (given) problems.push_back({field, "applies to the nlp method only", "--method nlp"});
    };
    nlp_only(req.fuel_mj.has_value() || req.fuel_free, req.fields.fuel_mj);
    nlp_only(req.battery_mj.has_value(), req.fields.battery_mj);
    nlp_only(req.battery_init_mj.has_value(), req.fields.battery_init_mj);
    nlp_only(req.variant != "nominal", req.fields.variant);
    nlp_only(req.compare.has_value(), req.fields.compare_fuel_mj);
    nlp_only(!req.plot_file.empty(), req.fields.plot);
    nlp_only(req.time_limit_s.has_value(), req.fields.time_limit_s);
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
  return in;
}

void check_mass(const engine::Car& car, double mass_kg, const std::string& field,
                std::vector<FieldProblem>& problems) {
  const Range mass{car.mass_car_kg, car.mass_car_kg + car.fuel_tank_capacity_kg, false, false};
  if (!(std::isfinite(mass_kg) && mass.contains(mass_kg))) {
    problems.push_back({field,
                        "is " + fmt::format("{:.6g}", mass_kg) + " kg; car '" + car.name +
                            "' weighs " + fmt::format("{:.6g}", car.mass_car_kg) +
                            " kg empty and holds " +
                            fmt::format("{:.6g}", car.fuel_tank_capacity_kg) + " kg of fuel",
                        mass.text("mass_kg")});
  }
}

std::string race_fuel_text(const NominalLap& nom) {
  return fmt::format("{:.6g}", nom.race_fuel_kg) + " kg (" +
         engine::race_fuel_source_name(nom.race_fuel_source) + ")";
}

// ---- QSS.

Report run_qss(const LapRequest& req, const Inputs& in) {
  const engine::Track track = resolve_track(req.track, req.step_m, req.fields.track);
  const NominalLap nom = nominal_lap(in.car, in.rules, 1);
  double mass_kg = nom.mass_kg;
  std::string mass_note = "mass " + fmt::format("{:.6g}", mass_kg) + " kg = car " +
                          fmt::format("{:.6g}", in.car.mass_car_kg) + " kg + half of " +
                          race_fuel_text(nom);
  if (req.mass_kg) {
    std::vector<FieldProblem> problems;
    check_mass(in.car, *req.mass_kg, req.fields.mass_kg, problems);
    if (!problems.empty()) throw InputError(std::move(problems));
    mass_kg = *req.mass_kg;
    mass_note = "mass " + fmt::format("{:.6g}", mass_kg) + " kg as requested";
  }
  engine::QssOptions options;
  options.mass_kg = mass_kg;
  const engine::QssResult r = engine::simulate_qss(track, in.car, in.rules, options);

  std::vector<std::string> notes{mass_note};
  for (const auto& n : r.notes) notes.push_back(n);
  auto note_limit = [&](const std::string& what, double used_j, double limit_j) {
    if (std::isfinite(limit_j) && used_j > limit_j) {
      notes.push_back(
          "unlimited-energy QSS: " + what + " " + fmt::format("{:.2f}", used_j * kMjPerJ) +
          " MJ exceeds the per-lap limit of " + fmt::format("{:.2f}", limit_j * kMjPerJ) + " MJ");
    }
  };
  note_limit("store -> MGU-K", r.es_to_k_j, in.rules.es_to_k_max_per_lap_j);
  note_limit("MGU-K -> store", r.k_to_es_j, in.rules.k_to_es_max_per_lap_j);
  if (std::abs(r.battery_delta_j) > in.rules.battery_window_j) {
    notes.push_back("unlimited-energy QSS: the store's net change of " +
                    fmt::format("{:.2f}", r.battery_delta_j * kMjPerJ) + " MJ exceeds its " +
                    fmt::format("{:.2f}", in.rules.battery_window_j * kMjPerJ) + " MJ window");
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
  d["mass_kg"] = mass_kg;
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
  row("mass_kg", mass_kg);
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

// ---- NLP.

engine::LapVariant parse_variant(const std::string& name, const std::string& field) {
  engine::LapVariant v;
  if (name == "nominal") return v;
  if (name == "bounds") {
    v.battery_path_bounds = true;
    return v;
  }
  std::string base = name;
  const std::string suffix = "-bounds";
  if (base.size() > suffix.size() &&
      base.compare(base.size() - suffix.size(), suffix.size(), suffix) == 0) {
    v.battery_path_bounds = true;
    base.resize(base.size() - suffix.size());
  }
  if (base == "in-lap") {
    v.pit = engine::PitVariant::kInLap;
  } else if (base == "out-lap") {
    v.pit = engine::PitVariant::kOutLap;
  } else {
    throw InputError(field, "unknown variant '" + name + "'",
                     "nominal | bounds | in-lap | out-lap | in-lap-bounds | out-lap-bounds");
  }
  return v;
}

// The engine's field names for the per-solve parameters, as the request names them.
std::string request_field(const std::string& engine_field, const LapRequestFields& f) {
  if (engine_field == "fuel_j") return f.fuel_mj;
  if (engine_field == "battery_delta_j") return f.battery_mj;
  if (engine_field == "battery_init_j") return f.battery_init_mj;
  if (engine_field == "mass_kg") return f.mass_kg;
  if (engine_field.rfind("variant", 0) == 0) return f.variant;
  if (engine_field.rfind("track", 0) == 0) return f.track + " (" + engine_field + ")";
  return "lap problem: " + engine_field;
}

json summary_json(const engine::LapSolution& s, const engine::Car& car,
                  const engine::Track& track) {
  json out = lap_summary_to_json(s);
  out["converged"] = s.converged();
  out["energy"]["fuel_kg"] = s.energy.fuel_j / car.h_lhv_j_per_kg;
  out["diagnostics"]["mgu_k_split_max_w"] = s.diagnostics.mgu_k_split_max_w;
  out["diagnostics"]["penalty_s"] = s.diagnostics.penalty_s;
  const auto& v = s.trajectory.v_mps;
  if (s.converged() && !v.empty()) {
    out["top_speed_kph"] = *std::max_element(v.begin(), v.end()) * kKphPerMps;
    out["average_speed_kph"] = track.length_m / s.lap_time_s * kKphPerMps;
    out["lift_and_coast_m"] = lift_and_coast_m(track, s.trajectory);
  } else {
    out["top_speed_kph"] = nullptr;
    out["average_speed_kph"] = nullptr;
    out["lift_and_coast_m"] = nullptr;
  }
  return out;
}

json parameters_json(const engine::LapProblem& p, const json& sources) {
  return {{"fuel_mj", p.model.fuel_energy ? json(p.fuel_j * kMjPerJ) : json(kFreeFuel)},
          {"battery_mj", p.battery_delta_j * kMjPerJ},
          {"mass_kg", p.mass_kg},
          {"battery_init_mj", p.battery_init_j * kMjPerJ},
          {"sources", sources}};
}

json number_or_null(double x, bool valid) {
  return valid ? json(x) : json(nullptr);
}

// One column of the summary table.
std::vector<json> summary_column(const engine::LapSolution& s, const json& summary,
                                 const engine::LapProblem& p) {
  const bool ok = s.converged();
  const auto& sens = summary["sensitivities"];
  auto sens_value = [&](const char* key) { return sens.is_null() ? json(nullptr) : sens[key]; };
  const auto& d = s.diagnostics;
  return {number_or_null(s.lap_time_s, ok),
          engine::to_string(s.status),
          d.iterations,
          d.wall_time_s,
          d.evaluation_time_s,
          p.model.fuel_energy ? json(p.fuel_j * kMjPerJ) : json(kFreeFuelLabel),
          p.battery_delta_j * kMjPerJ,
          p.mass_kg,
          p.battery_init_j * kMjPerJ,
          s.energy.fuel_j * kMjPerJ,
          summary["energy"]["fuel_kg"],
          s.energy.es_to_k_j * kMjPerJ,
          s.energy.k_to_es_j * kMjPerJ,
          s.energy.mgu_h_j * kMjPerJ,
          s.energy.battery_delta_j * kMjPerJ,
          sens_value("dt_dfuel_s_per_mj"),
          sens_value("dt_dbattery_s_per_mj"),
          sens_value("dt_dmass_s_per_kg"),
          summary["top_speed_kph"],
          summary["lift_and_coast_m"],
          summary["diagnostics"]["fuel_residual_j"],
          d.battery_residual_j,
          d.max_constraint_violation,
          d.complementarity_max_w,
          d.max_grip_usage};
}

const char* const kSummaryRows[] = {"lap_time_s",
                                    "status",
                                    "iterations",
                                    "wall_time_s",
                                    "evaluation_time_s",
                                    "fuel_allocation_mj",
                                    "battery_allocation_mj",
                                    "mass_kg",
                                    "battery_init_mj",
                                    "fuel_used_mj",
                                    "fuel_used_kg",
                                    "es_to_k_mj",
                                    "k_to_es_mj",
                                    "mgu_h_mj",
                                    "battery_delta_mj",
                                    "dt_dfuel_s_per_mj",
                                    "dt_dbattery_s_per_mj",
                                    "dt_dmass_s_per_kg",
                                    "top_speed_kph",
                                    "lift_and_coast_m",
                                    "fuel_residual_j",
                                    "battery_residual_j",
                                    "max_constraint_violation",
                                    "complementarity_max_w",
                                    "max_grip_usage"};

engine::LapSolution solve_or_throw(const engine::LapProblem& p, const engine::LapOptions& o,
                                   const LapRequestFields& fields) {
  engine::LapSolution s = engine::solve_lap(p, o);
  if (s.status == engine::LapStatus::kInvalidInput) {
    std::vector<FieldProblem> problems;
    for (const auto& q : s.input_problems)
      problems.push_back({request_field(q.field, fields), q.message, q.limit});
    if (problems.empty()) problems.push_back({"lap problem", s.reason, ""});
    throw InputError(std::move(problems));
  }
  return s;
}

Report run_nlp(const LapRequest& req) {
  const ResolvedLap lap = resolve_lap(req);
  const engine::LapProblem& p = lap.problem;
  const engine::LapSolution main = solve_or_throw(p, lap.options, req.fields);
  std::optional<engine::LapSolution> other;
  // The compare lap is solved cold, like a lap of its own: the same inputs give the same answer
  // whether a lap is the main or the compare lap.
  if (lap.compare) other = solve_or_throw(*lap.compare, lap.options, req.fields);

  Report report;
  auto& d = report.document;
  d["method"] = "nlp";
  d["track"] = {{"name", p.track.name},
                {"length_m", p.track.length_m},
                {"step_m", p.track.step_m},
                {"samples", p.track.size()}};
  d["car"] = p.car.name;
  d["regulations"] = p.rules.name;
  d["variant"] = variant_name(p.variant);
  d["parameters"] = lap.parameters;
  const NominalLap& nom = lap.nominal;
  const bool nominal_known = nom.race_laps > 0;
  d["nominal"] = {{"race_laps", nominal_known ? json(nom.race_laps) : json(nullptr)},
                  {"race_fuel_kg", nom.race_fuel_kg},
                  {"fuel_mj", number_or_null(nom.fuel_j * kMjPerJ, nominal_known)},
                  {"battery_mj", nom.battery_delta_j * kMjPerJ},
                  {"mass_kg", nom.mass_kg},
                  {"battery_init_mj", nom.battery_init_j * kMjPerJ}};
  const json summary = summary_json(main, p.car, p.track);
  for (auto it = summary.begin(); it != summary.end(); ++it) d[it.key()] = it.value();

  json corners = json::array();
  Table corner_table{"corners", {"corner", "s_m", "v_kph", "v_mps"}, {}};
  if (main.converged()) {
    const auto lap_corners = engine::lap_corners(main.trajectory);
    for (std::size_t k = 0; k < lap_corners.size(); ++k) {
      const double s = lap_corners[k].s_m;
      const double v = lap_corners[k].v_mps;
      corners.push_back({{"number", k + 1}, {"s_m", s}, {"v_mps", v}, {"v_kph", v * kKphPerMps}});
      corner_table.rows.push_back({json(k + 1), s, v * kKphPerMps, v});
    }
  }
  d["corners"] = corners;
  d["trajectory"] = trajectory_to_json(main.trajectory);

  std::vector<std::string> notes = lap.notes;
  auto add_solution_notes = [&](const engine::LapSolution& s, const std::string& who) {
    if (!s.converged() || s.status != engine::LapStatus::kOptimal)
      notes.push_back(who + std::string(engine::to_string(s.status)) + ": " + s.reason);
    for (const auto& w : s.warnings) notes.push_back(who + "warning: " + w);
  };
  auto add_free_fuel_note = [&](const engine::LapSolution& s, const engine::LapProblem& q,
                                const std::string& who) {
    if (q.model.fuel_energy || !s.converged()) return;
    notes.push_back(who + "free fuel: the lap burns " +
                    fmt::format("{:.3f}", s.energy.fuel_j * kMjPerJ) + " MJ (" +
                    fmt::format("{:.3f}", s.energy.fuel_j / q.car.h_lhv_j_per_kg) + " kg)");
  };
  add_solution_notes(main, other ? "lap: " : "");
  add_free_fuel_note(main, p, other ? "lap: " : "");

  Table table{"summary: " + p.track.name + ", " + p.car.name + ", " + p.rules.name + " (nlp, " +
                  variant_name(p.variant) + ")",
              {"quantity", other ? "lap" : "value"},
              {}};
  const auto main_column = summary_column(main, summary, p);
  for (std::size_t r = 0; r < main_column.size(); ++r) {
    table.rows.push_back({kSummaryRows[r], main_column[r]});
  }
  if (other) {
    const json cs = summary_json(*other, lap.compare->car, lap.compare->track);
    json c = cs;
    c["parameters"] = lap.compare_parameters;
    const bool both = main.converged() && other->converged();
    c["delta_lap_time_s"] = number_or_null(other->lap_time_s - main.lap_time_s, both);
    c["trajectory"] = trajectory_to_json(other->trajectory);
    d["compare"] = c;
    table.columns.push_back("compare");
    const auto col = summary_column(*other, cs, *lap.compare);
    for (std::size_t r = 0; r < col.size(); ++r) table.rows[r].push_back(col[r]);
    table.rows.push_back({"delta_lap_time_s", nullptr, c["delta_lap_time_s"]});
    add_solution_notes(*other, "compare: ");
    add_free_fuel_note(*other, *lap.compare, "compare: ");
  }
  report.tables.push_back(std::move(table));
  report.tables.push_back(std::move(corner_table));

  if (req.trajectory_table) {
    Table t{
        "trajectory",
        {"s_m", "t_s", "v_kph", "p_f_kw", "p_e_kw", "p_k_kw", "p_h_kw", "p_b_kw", "e_f_mj",
         "e_b_mj", "p_brake_front_kw", "p_brake_rear_kw", "r_wg", "grip_traction", "grip_braking"},
        {}};
    const auto& tr = main.trajectory;
    for (std::size_t i = 0; i < tr.s_m.size(); ++i) {
      t.rows.push_back({tr.s_m[i], tr.t_s[i], tr.v_mps[i] * kKphPerMps, tr.p_f_w[i] * kKwPerW,
                        tr.p_e_w[i] * kKwPerW, tr.p_k_w[i] * kKwPerW, tr.p_h_w[i] * kKwPerW,
                        tr.p_b_w[i] * kKwPerW, tr.e_f_j[i] * kMjPerJ, tr.e_b_j[i] * kMjPerJ,
                        tr.p_brake_front_w[i] * kKwPerW, tr.p_brake_rear_w[i] * kKwPerW, tr.r_wg[i],
                        tr.grip_traction[i], tr.grip_braking[i]});
    }
    report.tables.push_back(std::move(t));
  }

  if (!req.plot_file.empty()) {
    if (main.converged() && (!other || other->converged())) {
      std::vector<PlotLap> laps{{other ? "lap" : p.track.name, &main}};
      if (other) laps.push_back({"compare", &*other});
      auto fig = lap_plot_chart(
          p.track.name + ", " + p.car.name + ": " + fmt::format("{:.3f}", main.lap_time_s) + " s" +
              (other ? " vs " + fmt::format("{:.3f}", other->lap_time_s) + " s" : ""),
          p.track, laps);
      svg::write_svg_file(fig, req.plot_file, req.fields.plot);
      d["plot_file"] = req.plot_file;
      notes.push_back("wrote " + req.plot_file);
    } else {
      d["plot_file"] = nullptr;
      notes.push_back("no plot written: the solve did not converge");
    }
  }
  d["notes"] = notes;
  report.notes = notes;
  return report;
}

}  // namespace

ResolvedLap resolve_lap(const LapRequest& req) {
  const Inputs in = load_inputs(req);
  if (req.method != "nlp")
    throw InputError(req.fields.method, "resolve_lap needs the nlp method", "nlp");
  const engine::LapVariant variant = parse_variant(req.variant, req.fields.variant);
  engine::Track track = resolve_track(req.track, req.step_m, req.fields.track);
  if (variant.pit != engine::PitVariant::kNone && !track.has_pit_lane()) {
    throw InputError(req.fields.variant,
                     "track '" + track.name + "' has no pit lane for the " + req.variant,
                     "nominal | bounds on this track");
  }

  // The race laps: requested, else the track's (track data, api/track_io.hpp).
  std::optional<int> laps = req.laps;
  if (!laps && track.race_laps > 0) laps = track.race_laps;
  ResolvedLap out;
  out.nominal = nominal_lap(in.car, in.rules, laps.value_or(0));
  const NominalLap& nom = out.nominal;
  const bool fuel_needed = !req.fuel_mj && !req.fuel_free;
  if (fuel_needed && !laps) {
    throw InputError(req.fields.laps,
                     "track '" + track.name +
                         "' has no known race laps, so the nominal fuel "
                         "allocation is unknown: give the race laps or the fuel allocation (" +
                         req.fields.fuel_mj + ")",
                     "1 <= laps <= " + std::to_string(kLapsMax));
  }

  // One lap's parameters: requested, else `base` (nominal, or the main lap for a compare lap).
  std::vector<FieldProblem> problems;
  const double window_mj = in.rules.battery_window_j * kMjPerJ;
  auto set_parameters = [&](engine::LapProblem& p, const LapParameters& given,
                            const engine::LapProblem* base, const std::string& base_name,
                            const std::string& f_fuel, const std::string& f_batt,
                            const std::string& f_mass, const std::string& f_init) {
    json sources;
    auto pick = [&](const std::optional<double>& v, double fallback, double scale,
                    const char* key) {
      sources[key] = v ? "requested" : base_name;
      return v ? *v * scale : fallback;
    };
    p.fuel_j = pick(given.fuel_mj, base ? base->fuel_j : nom.fuel_j, 1e6, "fuel_mj");
    // The free-fuel lap drops (36); a lap given no fuel takes its base's mode (a compare lap
    // the main lap's, free or fixed), a lap given a number has (36).
    p.model.fuel_energy =
        given.fuel_mj || (!given.fuel_free && (base == nullptr || base->model.fuel_energy));
    if (given.fuel_free) sources["fuel_mj"] = "requested";
    if (!p.model.fuel_energy) p.fuel_j = 0.0;
    p.battery_delta_j = pick(given.battery_mj, base ? base->battery_delta_j : nom.battery_delta_j,
                             1e6, "battery_mj");
    p.mass_kg = pick(given.mass_kg, base ? base->mass_kg : nom.mass_kg, 1.0, "mass_kg");
    p.battery_init_j = pick(given.battery_init_mj, base ? base->battery_init_j : nom.battery_init_j,
                            1e6, "battery_init_mj");
    const Range fuel{0.0, kFuelMaxMj, true, false};
    if (p.model.fuel_energy && !(std::isfinite(p.fuel_j) && fuel.contains(p.fuel_j * kMjPerJ)))
      problems.push_back({f_fuel, "is " + fmt::format("{:.6g}", p.fuel_j * kMjPerJ) + " MJ",
                          fuel.text("fuel_mj")});
    const Range batt{-window_mj, window_mj, false, false};
    if (!(std::isfinite(p.battery_delta_j) && batt.contains(p.battery_delta_j * kMjPerJ)))
      problems.push_back({f_batt,
                          "is " + fmt::format("{:.6g}", p.battery_delta_j * kMjPerJ) +
                              " MJ; the store's window is " + fmt::format("{:.6g}", window_mj) +
                              " MJ",
                          batt.text("battery_mj")});
    check_mass(in.car, p.mass_kg, f_mass, problems);
    const Range init{0.0, window_mj, false, false};
    if (!f_init.empty() &&
        !(std::isfinite(p.battery_init_j) && init.contains(p.battery_init_j * kMjPerJ)))
      problems.push_back({f_init, "is " + fmt::format("{:.6g}", p.battery_init_j * kMjPerJ) + " MJ",
                          init.text("battery_init_mj")});
    return sources;
  };

  engine::LapProblem& p = out.problem;
  p.track = std::move(track);
  p.car = in.car;
  p.rules = in.rules;
  p.variant = variant;
  const json sources = set_parameters(
      p,
      LapParameters{req.fuel_mj, req.battery_mj, req.mass_kg, req.battery_init_mj, req.fuel_free},
      nullptr, "nominal", req.fields.fuel_mj, req.fields.battery_mj, req.fields.mass_kg,
      req.fields.battery_init_mj);
  out.parameters = parameters_json(p, sources);
  if (req.compare) {
    engine::LapProblem c = p;
    LapParameters given = *req.compare;
    given.battery_init_mj.reset();  // the compare lap starts where the main lap does
    const json cs = set_parameters(c, given, &p, "lap", req.fields.compare_fuel_mj,
                                   req.fields.compare_battery_mj, req.fields.compare_mass_kg, "");
    out.compare_parameters = parameters_json(c, cs);
    out.compare = std::move(c);
  }
  if (!problems.empty()) throw InputError(std::move(problems));

  if (req.time_limit_s) out.options.max_cpu_time_s = *req.time_limit_s;
  if (fuel_needed) {
    out.notes.push_back("fuel allocation " + fmt::format("{:.3f}", p.fuel_j * kMjPerJ) +
                        " MJ = " + race_fuel_text(nom) + " x " +
                        fmt::format("{:.6g}", in.car.h_lhv_j_per_kg * kMjPerJ) + " MJ/kg / " +
                        std::to_string(nom.race_laps) + " laps");
  }
  if (!p.model.fuel_energy || (out.compare && !out.compare->model.fuel_energy)) {
    // The free-fuel lap (docs/lap-solver.md, "The free-fuel lap").
    const double p_f_max_w = engine::fuel_power_max_w(in.rules, in.car.h_lhv_j_per_kg);
    out.notes.push_back(
        std::string(p.model.fuel_energy ? "compare lap: " : "") +
        "fuel free: the fuel allocation (36) E_f(S) = Delta E_f is dropped and only the fuel-flow "
        "limit (27) P_f <= " +
        fmt::format("{:.1f}", p_f_max_w * kKwPerW) +
        " kW binds; energy.fuel_mj is the fuel the lap burns, and dT/dDelta E_f does not apply "
        "(null: there is no allocation to change)");
  }
  if (!req.mass_kg) {
    out.notes.push_back("mass " + fmt::format("{:.6g}", p.mass_kg) + " kg = car " +
                        fmt::format("{:.6g}", in.car.mass_car_kg) + " kg + half of " +
                        race_fuel_text(nom));
  }
  if (!req.battery_mj || !req.battery_init_mj) {
    out.notes.push_back(
        "battery allocation " + fmt::format("{:.6g}", p.battery_delta_j * kMjPerJ) +
        " MJ, initial battery energy " + fmt::format("{:.6g}", p.battery_init_j * kMjPerJ) + " MJ" +
        (req.battery_mj && !req.battery_init_mj ? " (nominal)" : "") +
        (variant.battery_path_bounds ? "" : " (bounds off: E_b,init only shifts E_b)"));
  }
  return out;
}

Report run_lap(const LapRequest& req) {
  if (req.method == "nlp") return run_nlp(req);
  const Inputs in = load_inputs(req);
  return run_qss(req, in);
}

std::string lap_failure(const Report& report) {
  auto failed = [](const json& d) {
    return d.is_object() && d.contains("converged") && !d["converged"].get<bool>();
  };
  const json& d = report.document;
  auto text = [](const json& x, const std::string& who) {
    const std::string status = x.value("status", std::string("failed"));
    const std::string reason = x.value("reason", std::string());
    // The solver's reasons often start with the status already.
    if (reason.rfind(status, 0) == 0) return who + reason;
    return who + status + ": " + reason;
  };

  if (failed(d)) return text(d, "");
  if (d.contains("compare") && failed(d["compare"])) return text(d["compare"], "compare lap ");
  return {};
}

json trajectory_to_json(const engine::LapTrajectory& t) {
  return {{"s_m", t.s_m},
          {"t_s", t.t_s},
          {"v_mps", t.v_mps},
          {"p_f_w", t.p_f_w},
          {"p_e_w", t.p_e_w},
          {"p_k_w", t.p_k_w},
          {"p_h_w", t.p_h_w},
          {"p_b_w", t.p_b_w},
          {"e_f_j", t.e_f_j},
          {"e_b_j", t.e_b_j},
          {"p_brake_front_w", t.p_brake_front_w},
          {"p_brake_rear_w", t.p_brake_rear_w},
          {"r_wg", t.r_wg},
          {"brake_balance_slack_w", t.brake_balance_slack_w},
          {"grip_traction", t.grip_traction},
          {"grip_braking", t.grip_braking}};
}

}  // namespace pitwall::api
