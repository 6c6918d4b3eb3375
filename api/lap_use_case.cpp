#include "api/lap_use_case.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "api/lap_plot.hpp"
#include "api/track_io.hpp"
#include "engine/lap/lap_solver.hpp"
#include "engine/model/error.hpp"

namespace pitwall::api {
namespace {

using engine::FieldProblem;
using engine::InputError;
using nlohmann::json;

constexpr double kMjPerJ = 1e-6;
constexpr double kKphPerMps = 3.6;

// ---- QSS.

LapResult compute_qss(const LapRequest& req, const LapInputFiles& in) {
  QssLapResult q;
  q.track = resolve_track(req.track, req.step_m, req.fields.track);
  q.car = in.car;
  q.rules = in.rules;
  const NominalLap nom = nominal_lap(in.car, in.rules, 1);
  q.mass_kg = nom.mass_kg;
  std::string mass_note = "mass " + fmt::format("{:.6g}", q.mass_kg) + " kg = car " +
                          fmt::format("{:.6g}", in.car.mass_car_kg) + " kg + half of " +
                          race_fuel_text(nom);
  if (req.mass_kg) {
    std::vector<FieldProblem> problems;
    check_lap_mass(in.car, *req.mass_kg, req.fields.mass_kg, problems);
    if (!problems.empty()) throw InputError(std::move(problems));
    q.mass_kg = *req.mass_kg;
    mass_note = "mass " + fmt::format("{:.6g}", q.mass_kg) + " kg as requested";
  }
  engine::QssOptions options;
  options.mass_kg = q.mass_kg;
  q.qss = engine::simulate_qss(q.track, in.car, in.rules, options);
  const engine::QssResult& r = q.qss;
  q.fuel_kg = r.fuel_j / in.car.h_lhv_j_per_kg;
  for (const auto& a : r.apexes)
    q.min_corner_speed_mps = std::min(q.min_corner_speed_mps.value_or(a.v_mps), a.v_mps);

  LapResult out;
  out.method = req.method;
  out.trajectory_table = req.trajectory_table;
  out.notes.push_back(mass_note);
  for (const auto& n : r.notes) out.notes.push_back(n);
  auto note_limit = [&](const std::string& what, double used_j, double limit_j) {
    if (std::isfinite(limit_j) && used_j > limit_j) {
      out.notes.push_back(
          "unlimited-energy QSS: " + what + " " + fmt::format("{:.2f}", used_j * kMjPerJ) +
          " MJ exceeds the per-lap limit of " + fmt::format("{:.2f}", limit_j * kMjPerJ) + " MJ");
    }
  };
  note_limit("store -> MGU-K", r.es_to_k_j, in.rules.es_to_k_max_per_lap_j);
  note_limit("MGU-K -> store", r.k_to_es_j, in.rules.k_to_es_max_per_lap_j);
  if (std::abs(r.battery_delta_j) > in.rules.battery_window_j) {
    out.notes.push_back("unlimited-energy QSS: the store's net change of " +
                        fmt::format("{:.2f}", r.battery_delta_j * kMjPerJ) + " MJ exceeds its " +
                        fmt::format("{:.2f}", in.rules.battery_window_j * kMjPerJ) + " MJ window");
  }
  out.qss = std::move(q);
  return out;
}

// ---- NLP.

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

// Solves one lap; the solver's input problems (it checks its inputs itself) become the
// request's InputError.
SolvedLap solve(const engine::LapProblem& p, const engine::LapOptions& o,
                const LapRequestFields& fields) {
  SolvedLap out;
  out.solution = engine::solve_lap(p, o);
  const engine::LapSolution& s = out.solution;
  if (s.status == engine::LapStatus::kInvalidInput) {
    std::vector<FieldProblem> problems;
    for (const auto& q : s.input_problems)
      problems.push_back({request_field(q.field, fields), q.message, q.limit});
    if (problems.empty()) problems.push_back({"lap problem", s.reason, ""});
    throw InputError(std::move(problems));
  }
  out.fuel_kg = s.energy.fuel_j / p.car.h_lhv_j_per_kg;
  const auto& v = s.trajectory.v_mps;
  if (s.converged() && !v.empty()) {
    out.top_speed_kph = *std::max_element(v.begin(), v.end()) * kKphPerMps;
    out.average_speed_kph = p.track.length_m / s.lap_time_s * kKphPerMps;
    out.lift_and_coast_m = lift_and_coast_m(p.track, s.trajectory);
    const auto full = engine::full_power_distances(
        p.track, s.trajectory, engine::fuel_power_max_w(p.rules, p.car.h_lhv_j_per_kg));
    out.full_power_m = full.full_power_m;
    out.full_power_harvest_m = full.full_power_harvest_m;
  }
  return out;
}

void add_solution_notes(const SolvedLap& lap, const engine::LapProblem& p, const std::string& who,
                        std::vector<std::string>& notes) {
  const engine::LapSolution& s = lap.solution;
  if (!s.converged() || s.status != engine::LapStatus::kOptimal)
    notes.push_back(who + std::string(engine::to_string(s.status)) + ": " + s.reason);
  for (const auto& w : s.warnings) notes.push_back(who + "warning: " + w);
  if (p.model.fuel_energy || !s.converged()) return;
  notes.push_back(who + "free fuel: the lap burns " +
                  fmt::format("{:.3f}", s.energy.fuel_j * kMjPerJ) + " MJ (" +
                  fmt::format("{:.3f}", s.energy.fuel_j / p.car.h_lhv_j_per_kg) + " kg)");
}

// The Fig. 5 plot of the laps, when every lap converged.
LapPlotResult write_plot(const NlpLapResult& r, const std::string& file, const std::string& field) {
  const engine::LapProblem& p = r.resolved.problem;
  const engine::LapSolution& main = r.lap.solution;
  const engine::LapSolution* other = r.compare ? &r.compare->solution : nullptr;
  if (!main.converged() || (other != nullptr && !other->converged())) return {file, false};
  std::vector<PlotLap> laps{{other != nullptr ? "lap" : p.track.name, &main}};
  if (other != nullptr) laps.push_back({"compare", other});
  const auto fig = lap_plot_chart(
      p.track.name + ", " + p.car.name + ": " + fmt::format("{:.3f}", main.lap_time_s) + " s" +
          (other != nullptr ? " vs " + fmt::format("{:.3f}", other->lap_time_s) + " s" : ""),
      p.track, laps);
  svg::write_svg_file(fig, file, field);
  return {file, true};
}

LapResult compute_nlp(const LapRequest& req) {
  LapResult out;
  out.method = "nlp";
  out.trajectory_table = req.trajectory_table;
  NlpLapResult r;
  r.resolved = resolve_lap(req);
  const ResolvedLap& lap = r.resolved;
  r.lap = solve(lap.problem, lap.options, req.fields);
  // The compare lap is solved cold, like a lap of its own: the same inputs give the same answer
  // whether a lap is the main or the compare lap.
  if (lap.compare) r.compare = solve(*lap.compare, lap.options, req.fields);
  if (r.lap.solution.converged()) r.corners = engine::lap_corners(r.lap.solution.trajectory);

  out.notes = lap.notes;
  add_solution_notes(r.lap, lap.problem, r.compare ? "lap: " : "", out.notes);
  if (r.compare) add_solution_notes(*r.compare, *lap.compare, "compare: ", out.notes);
  if (!req.plot_file.empty()) {
    out.plot = write_plot(r, req.plot_file, req.fields.plot);
    out.notes.push_back(out.plot->written ? "wrote " + req.plot_file
                                          : "no plot written: the solve did not converge");
  }
  out.nlp = std::move(r);
  return out;
}

}  // namespace

LapResult compute_lap(const LapRequest& req) {
  if (req.method == "nlp") return compute_nlp(req);
  const LapInputFiles in = load_inputs(req);
  return compute_qss(req, in);
}

Report run_lap(const LapRequest& req) {
  return present_lap(compute_lap(req));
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

}  // namespace pitwall::api
