#include "api/race_use_cases.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "api/post_evaluation.hpp"
#include "api/race_plots.hpp"
#include "api/race_report.hpp"
#include "api/svg_plot.hpp"
#include "engine/model/error.hpp"
#include "engine/race/fuel_sweep.hpp"
#include "engine/race/mpc.hpp"
#include "engine/race/overtake_scenario.hpp"
#include "engine/race/race_feasibility.hpp"
#include "engine/race/race_plan.hpp"
#include "engine/race/race_solver.hpp"

namespace pitwall::api {
namespace {

using engine::InputError;
using engine::LapKind;
using nlohmann::json;

constexpr double kMj = 1e-6;

// Pit stops from in-lap numbers: each in 1..N-1 (the out-lap must exist), no two sharing a lap
// (an in-lap right after another stop's in-lap would be that stop's out-lap).
std::vector<engine::PitStop> pit_stops(const std::vector<int>& in_laps, int n,
                                       const std::string& field) {
  std::vector<engine::FieldProblem> problems;
  std::vector<int> sorted = in_laps;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < in_laps.size(); ++i) {
    const int l = in_laps[i];
    if (l < 1 || l > n - 1)
      problems.push_back({field,
                          "in-lap " + std::to_string(l) +
                              " does not exist or has no out-lap in a race of " +
                              std::to_string(n) + " laps",
                          "1.." + std::to_string(n - 1)});
  }
  for (std::size_t i = 1; i < sorted.size(); ++i) {
    if (sorted[i] - sorted[i - 1] < 2)
      problems.push_back({field,
                          "pit stops after laps " + std::to_string(sorted[i - 1]) + " and " +
                              std::to_string(sorted[i]) + " overlap (lap " +
                              std::to_string(sorted[i - 1] + 1) + " is the first one's out-lap)",
                          "in-laps at least 2 laps apart"});
  }
  if (!problems.empty()) throw InputError(problems);
  std::vector<engine::PitStop> out;
  for (int l : sorted) out.push_back({l});
  return out;
}

// The lap kinds the events need, and which event needs each (for the missing-map message).
std::set<LapKind> kinds_of(const engine::RaceEvents& e, std::map<LapKind, std::string>& why) {
  std::set<LapKind> kinds;
  for (const auto& p : e.pit_stops) {
    kinds.insert(LapKind::kInLap);
    kinds.insert(LapKind::kOutLap);
    if (!why.count(LapKind::kInLap)) {
      why[LapKind::kInLap] = "the pit stop at the end of lap " + std::to_string(p.in_lap);
      why[LapKind::kOutLap] = "the out-lap " + std::to_string(p.in_lap + 1) +
                              " of the pit stop at the end of lap " + std::to_string(p.in_lap);
    }
  }
  for (const auto& s : e.safety_cars) {
    kinds.insert(LapKind::kSafetyCar);
    if (!why.count(LapKind::kSafetyCar))
      why[LapKind::kSafetyCar] = "the safety car from lap " + std::to_string(s.first_lap);
  }
  return kinds;
}

json events_json(const engine::RaceEvents& e, const char* forced_key = "forced") {
  json pits = json::array(), scs = json::array(), forced = json::array();
  for (const auto& p : e.pit_stops) pits.push_back({{"in_lap", p.in_lap}});
  for (const auto& s : e.safety_cars)
    scs.push_back({{"first_lap", s.first_lap}, {"last_lap", s.last_lap}});
  for (const auto& f : e.forced) {
    json item{{"lap", f.lap}};
    item["fuel_mj"] = f.fuel_j ? json(*f.fuel_j * kMj) : json();
    item["battery_mj"] = f.battery_delta_j ? json(*f.battery_delta_j * kMj) : json();
    forced.push_back(item);
  }
  return {{"pit_stops", pits}, {"safety_cars", scs}, {forced_key, forced}};
}

json start_document(const ResolvedRace& race) {
  return race.header;
}

// Round a kilogram figure up to the 0.01 kg the messages print, so ">= 88.01 kg" suffices.
double ceil_centi(double kg) {
  return std::ceil(kg * 100.0 - 1e-6) / 100.0;
}

// A fuel load too small to finish is bad input naming it, with the least fuel load that
// finishes: exact (engine::finishing_fuel_load_range: the maps' smallest allocations, the
// reserve and every lap's map mass range). No fuel load at all finishing, or one too large,
// is left to the solve, which reports it as infeasible with the binding constraint.
void check_fuel_lasts(const engine::RaceProblem& p, const std::string& field) {
  const engine::FuelLoadRange r = engine::finishing_fuel_load_range(p);
  if (r.empty() || r.contains(p.fuel_load_kg) || p.fuel_load_kg > r.max_kg) return;
  throw InputError(field,
                   "a fuel load of " + fmt::format("{:.2f}", p.fuel_load_kg) +
                       " kg is too small to finish: " + engine::explain_minimum_fuel_load(p, r) +
                       "; the least fuel load that finishes is " + fmt::format("{:.3f}", r.min_kg) +
                       " kg" + engine::above_tank(p, r.min_kg),
                   ">= " + fmt::format("{:.2f}", ceil_centi(r.min_kg)) + " kg");
}

// The same for a measurement: the fuel used so far leaves too little for laps k..N.
void check_fuel_remains(const engine::RaceProblem& p, const std::string& field) {
  const engine::FuelLoadRange r = engine::finishing_fuel_load_range(p);
  if (r.empty() || r.contains(p.fuel_load_kg) || p.fuel_load_kg > r.max_kg) return;
  // R_k = m_f - used must be at least r.min_kg - used (finishing_fuel_load_range).
  const double used_kg = p.initial_fuel_used_j / p.h_lhv_j_per_kg;
  const double max_used_mj = (p.fuel_load_kg - (r.min_kg - used_kg)) * p.h_lhv_j_per_kg * kMj;
  throw InputError(
      field,
      fmt::format("{:.2f}", p.initial_fuel_used_j * kMj) + " MJ used leaves " +
          fmt::format("{:.2f}", p.fuel_budget_j() * kMj) + " MJ of the " +
          fmt::format("{:.2f}", p.fuel_load_kg) + " kg fuel load, too little for laps " +
          std::to_string(p.first_lap) + ".." + std::to_string(p.first_lap + p.lap_count() - 1) +
          ": " + engine::explain_minimum_fuel_load(p, r),
      "<= " + fmt::format("{:.2f}", std::floor(max_used_mj * 100.0 + 1e-6) / 100.0) + " MJ used");
}

void write_plot(const svg::Chart& chart, const std::string& file, const std::string& field,
                Report& report) {
  if (file.empty()) return;
  svg::write_svg_file(chart, file, field);
  report.document["plot_file"] = file;
  report.notes.push_back("wrote " + file);
}

// Post-evaluation of plans (tags 0, 1, ...) with the lap solver in worker processes.
struct PostEvalRun {
  PostEvalRequest request;
  PostEvaluation result;
};
PostEvalRun run_post_evaluation(const ResolvedRace& race, const PostEvalOptions& options,
                                const std::vector<const engine::RacePlan*>& plans) {
  if (options.worker_command.empty())
    throw std::invalid_argument("post-evaluation needs the worker command");
  PostEvalRun run;
  run.request.worker_command = options.worker_command;
  run.request.workers = options.workers;
  for (std::size_t i = 0; i < plans.size(); ++i) add_plan_laps(run.request, *plans[i], i);
  for (const auto& l : run.request.laps) {
    if (!run.request.setups.count(l.kind)) run.request.setups[l.kind] = lap_setup_for(race, l.kind);
  }
  run.result = post_evaluate(run.request);
  return run;
}

void add_maps_notes(const ResolvedRace& race, Report& report) {
  for (const auto& m : race.maps) {
    report.notes.push_back(std::string(engine::lap_kind_name(m.kind)) + " map: " +
                           (m.stored.path.empty() ? m.stored.id : m.stored.path.string()));
  }
  for (const auto& n : race.notes) report.notes.push_back(n);
  report.notes.push_back("fuel load " + fmt::format("{:.2f}", race.setup.fuel_load_kg) + " kg (" +
                         race.fuel_load_source + ")");
}

}  // namespace

// ---- plan ----------------------------------------------------------------------------------

Report plan_race(const PlanRequest& req) {
  const RaceFields& f = req.race.fields;
  return with_race_fields(f, [&] {
    const int n = race_laps(req.race);
    engine::RaceEvents events;
    events.pit_stops = pit_stops(req.pit_laps, n, f.pit_laps);
    std::map<LapKind, std::string> why;
    const auto kinds = kinds_of(events, why);
    const ResolvedRace race = resolve_race(req.race, kinds, why);
    const engine::RaceProblem problem = engine::race_problem(race.setup, events);
    check_fuel_lasts(problem, f.fuel_kg);

    const engine::RaceSolution optimal = engine::solve_race(problem);
    const engine::RacePlan heuristic = engine::heuristic_plan(problem);

    Report report;
    report.document = start_document(race);
    json pits = json::array();
    for (const auto& p : events.pit_stops) pits.push_back(p.in_lap);
    report.document["pit_laps"] = pits;
    report.document["optimal"] = solution_json(optimal);
    report.document["heuristic"] = plan_json(heuristic);
    const std::string failure = solution_failure("optimal plan (Problem 1)", optimal);
    report.document["ok"] = failure.empty();
    report.document["failure"] = failure;
    add_maps_notes(race, report);
    if (!optimal.ok()) {
      report.document["gain_s"] = nullptr;
      report.tables.push_back(plan_table("heuristic plan (69), map lap times", heuristic));
      return report;
    }
    // Δ := heuristic - optimal, as in Fig. 12.
    const engine::PlanComparison diff = engine::compare_plans(optimal.plan, heuristic);
    report.document["gain_s"] = diff.total_s;
    report.document["comparison"] = comparison_json(optimal.plan, diff);

    std::optional<PostEvalRun> post;
    if (req.post_evaluation.enabled) {
      post = run_post_evaluation(race, req.post_evaluation, {&optimal.plan, &heuristic});
      const auto so = summarize_post_evaluation(post->request, post->result, 0);
      const auto sh = summarize_post_evaluation(post->request, post->result, 1);
      const bool both = std::isfinite(so.race_time_s) && std::isfinite(sh.race_time_s);
      report.document["post_evaluation"] = {
          {"optimal", post_evaluation_json(post->request, post->result, 0)},
          {"heuristic", post_evaluation_json(post->request, post->result, 1)},
          {"gain_s", both ? json(sh.race_time_s - so.race_time_s) : json()},
          {"failed", post->result.failed},
          {"workers", post->result.workers},
          {"chains", post->result.chains},
          {"wall_time_s", post->result.wall_time_s}};
      if (post->result.failed > 0) {
        report.document["ok"] = false;
        report.document["failure"] = "post-evaluation: " + std::to_string(post->result.failed) +
                                     " lap solves failed (see post_evaluation.*.laps)";
      }
    }

    // Tables: per lap, then the summary.
    Table laps{
        "optimal vs heuristic per lap (Δ := heuristic - optimal)",
        {"lap", "kind", "opt_fuel_mj", "opt_battery_mj", "opt_battery_start_mj", "opt_mass_kg",
         "opt_lap_time_s", "heur_fuel_mj", "heur_battery_mj", "heur_battery_start_mj",
         "heur_lap_time_s", "delta_lap_time_s", "delta_race_time_s"},
        {}};
    if (post) {
      laps.columns.push_back("opt_solver_lap_time_s");
      laps.columns.push_back("heur_solver_lap_time_s");
    }
    const std::size_t count = optimal.plan.laps.size();
    for (std::size_t i = 0; i < count; ++i) {
      const auto& o = optimal.plan.laps[i];
      const auto& h = heuristic.laps[i];
      std::vector<json> row{o.lap,
                            engine::lap_kind_name(o.kind),
                            o.fuel_j * kMj,
                            o.battery_delta_j * kMj,
                            o.battery_j * kMj,
                            o.mass_kg,
                            o.lap_time_s,
                            h.fuel_j * kMj,
                            h.battery_delta_j * kMj,
                            h.battery_j * kMj,
                            h.lap_time_s,
                            diff.lap_time_diff_s[i],
                            diff.race_time_diff_s[i + 1]};
      if (post) {
        row.push_back(finite_or_null(post->result.laps[i].lap_time_s));
        row.push_back(finite_or_null(post->result.laps[count + i].lap_time_s));
      }
      laps.rows.push_back(std::move(row));
    }
    Table summary{
        "race summary", {"quantity", "optimal", "heuristic", "heuristic_minus_optimal"}, {}};
    auto row3 = [&](const std::string& q, double a, double b) {
      summary.rows.push_back({q, finite_or_null(a), finite_or_null(b), finite_or_null(b - a)});
    };
    row3("race_time_s (map)", optimal.plan.race_time_s, heuristic.race_time_s);
    row3("fuel_mj", optimal.plan.fuel_energy_j * kMj, heuristic.fuel_energy_j * kMj);
    row3("fuel_left_kg", optimal.plan.fuel_left_kg, heuristic.fuel_left_kg);
    row3("battery_end_mj", optimal.plan.final_battery_j * kMj, heuristic.final_battery_j * kMj);
    row3("mass_end_kg", optimal.plan.final_mass_kg, heuristic.final_mass_kg);
    if (post) {
      const auto so = summarize_post_evaluation(post->request, post->result, 0);
      const auto sh = summarize_post_evaluation(post->request, post->result, 1);
      row3("race_time_s (lap solver)", so.race_time_s, sh.race_time_s);
      summary.rows.push_back({"map_error_race_s (map - solver)",
                              finite_or_null(so.race_time_error_s),
                              finite_or_null(sh.race_time_error_s), nullptr});
      summary.rows.push_back(
          {"map_error_max_abs_lap_s", so.max_abs_error_s, sh.max_abs_error_s, nullptr});
    }
    summary.rows.push_back({"solver",
                            std::string(engine::race_status_name(optimal.status)) + ", " +
                                std::to_string(optimal.diagnostics.iterations) + " iterations, " +
                                fmt::format("{:.1f}", optimal.diagnostics.wall_time_s * 1e3) +
                                " ms",
                            "eq. (69)", nullptr});
    report.tables.push_back(std::move(laps));
    report.tables.push_back(std::move(summary));
    report.notes.push_back("race-time gain of the optimal plan over the heuristic: " +
                           fmt::format("{:.3f}", diff.total_s) + " s (map lap times)");
    if (post) {
      const json& g = report.document["post_evaluation"]["gain_s"];
      report.notes.push_back("race-time gain re-solved with the lap solver: " +
                             (g.is_number() ? fmt::format("{:.3f}", g.get<double>()) + " s" : "-"));
    }
    for (const auto& w : optimal.plan.warnings) report.notes.push_back("optimal: " + w);
    for (const auto& w : heuristic.warnings) report.notes.push_back("heuristic: " + w);
    write_plot(plan_chart("Optimal vs heuristic energy allocation (paper Fig. 12), " +
                              req.race.track + ", " + std::to_string(n) + " laps",
                          optimal.plan, heuristic, diff, req.pit_laps),
               req.plot_file, f.plot, report);
    return report;
  });
}

// ---- sweep ---------------------------------------------------------------------------------

Report sweep_fuel(const SweepRequest& req) {
  RaceBase base = req.race;
  RaceFields& f = base.fields;
  return with_race_fields(f, [&] {
    const int n = race_laps(base);
    engine::RaceEvents events;
    events.pit_stops = pit_stops(req.pit_laps, n, f.pit_laps);
    if (req.points < 2 || req.points > kSweepPointsMax)
      throw InputError(f.points, "a sweep needs at least two points",
                       "2 <= points <= " + std::to_string(kSweepPointsMax));
    // The race is resolved at the top of the range (errors about it name the range's end).
    std::map<LapKind, std::string> why;
    const auto kinds = kinds_of(events, why);
    RaceBase probe = base;
    probe.fuel_kg = req.to_kg;
    probe.fields.fuel_kg = f.to_kg;
    const ResolvedRace race = resolve_race(probe, kinds, why);
    const double to = race.setup.fuel_load_kg;
    const double from = req.from_kg.value_or(0.85 * race.fuel_load_max_kg);
    if (!(from < to))
      throw InputError(f.from_kg,
                       "the sweep's range is empty: " + fmt::format("{:.4g}", from) +
                           " kg is not below " + fmt::format("{:.4g}", to) + " kg",
                       "< " + fmt::format("{:.4g}", to) + " kg (--to-kg)");
    // A range starting below the least fuel load that finishes (even below the map's mass
    // range) is not an error: those points are infeasible, minimum_fuel_load_kg says where the
    // curve starts.
    // The problem is built (and validated) where the first lap's map has data, so that a range
    // wholly below it still gives its infeasible points; the sweep sets each point's fuel load.
    engine::RaceSetup at_top = race.setup;
    const auto& mass = race.map_of(LapKind::kNormal)->model->ranges().mass_kg;
    at_top.fuel_load_kg =
        std::max(to, std::min(mass.min - at_top.car_mass_kg, at_top.fuel_load_max_kg));
    const engine::RaceProblem problem = engine::race_problem(at_top, events);
    engine::FuelSweepOptions options;
    options.fuel_min_kg = from;
    options.fuel_max_kg = to;
    options.points = req.points;
    options.refine = req.refine;
    options.refine_tolerance_kg = req.refine_tolerance_kg;
    const engine::FuelSweepResult sweep = engine::sweep_fuel_load(problem, options);

    Report report;
    report.document = start_document(race);
    report.document.erase("fuel_load_kg");
    report.document.erase("fuel_load_source");
    auto point_json = [&](const engine::FuelSweepPoint& p) {
      return json{{"fuel_load_kg", p.fuel_load_kg},
                  {"status", engine::race_status_name(p.status)},
                  {"race_time_s", finite_or_null(p.race_time_s)},
                  {"iterations", p.iterations},
                  {"wall_time_s", p.wall_time_s}};
    };
    json points = json::array(), refinement = json::array();
    for (const auto& p : sweep.points) points.push_back(point_json(p));
    for (const auto& p : sweep.refinement) refinement.push_back(point_json(p));
    const bool found = std::isfinite(sweep.optimal_race_time_s);
    // Fig. 13's reading: the cost of a fuel load 5 % off the optimum.
    json sensitivity = nullptr;
    if (const auto c = engine::fuel_load_sensitivity(sweep)) {
      sensitivity = {{"minus_5pct_fuel_kg", c->minus_5pct_fuel_kg},
                     {"minus_5pct_cost_s", finite_or_null(c->minus_5pct_cost_s)},
                     {"minus_5pct_cost_pct", finite_or_null(c->minus_5pct_cost_pct)},
                     {"plus_5pct_fuel_kg", c->plus_5pct_fuel_kg},
                     {"plus_5pct_cost_s", finite_or_null(c->plus_5pct_cost_s)},
                     {"plus_5pct_cost_pct", finite_or_null(c->plus_5pct_cost_pct)}};
    }
    report.document["sweep"] = {{"from_kg", from},
                                {"to_kg", to},
                                {"points", req.points},
                                {"refine", req.refine},
                                {"refine_tolerance_kg", req.refine_tolerance_kg}};
    report.document["points"] = points;
    report.document["refinement"] = refinement;
    report.document["minimum_fuel_load_kg"] = finite_or_null(sweep.minimum_fuel_load_kg);
    report.document["maximum_fuel_load_kg"] = finite_or_null(sweep.maximum_fuel_load_kg);
    report.document["optimal_fuel_load_kg"] = finite_or_null(sweep.optimal_fuel_load_kg);
    report.document["optimal_race_time_s"] = finite_or_null(sweep.optimal_race_time_s);
    report.document["optimum_at_edge"] = sweep.optimum_at_edge;
    report.document["sensitivity"] = sensitivity;
    report.document["warnings"] = sweep.warnings;
    report.document["wall_time_s"] = sweep.wall_time_s;
    report.document["ok"] = found;
    std::string failure;
    if (!found)
      failure = std::isfinite(sweep.minimum_fuel_load_kg)
                    ? "no fuel load of the range gave a race plan (the least fuel load that "
                      "finishes is " +
                          fmt::format("{:.3f}", sweep.minimum_fuel_load_kg) + " kg)"
                    : "no fuel load finishes the race on these maps";
    report.document["failure"] = failure;

    Table t{
        "race time against the fuel load (paper Fig. 13)",
        {"fuel_load_kg", "status", "race_time_s", "vs_optimum_s", "vs_optimum_pct", "iterations"},
        {}};
    for (const auto& p : sweep.points) {
      const bool ok = std::isfinite(p.race_time_s) && found;
      t.rows.push_back(
          {p.fuel_load_kg, engine::race_status_name(p.status), finite_or_null(p.race_time_s),
           ok ? json(p.race_time_s - sweep.optimal_race_time_s) : json(),
           ok ? json(100.0 * (p.race_time_s / sweep.optimal_race_time_s - 1.0)) : json(),
           p.iterations});
    }
    Table s{"optimum", {"quantity", "value"}, {}};
    s.rows.push_back({"optimal_fuel_load_kg", finite_or_null(sweep.optimal_fuel_load_kg)});
    s.rows.push_back({"optimal_race_time_s", finite_or_null(sweep.optimal_race_time_s)});
    s.rows.push_back(
        {"minimum_fuel_load_kg (finishes)", finite_or_null(sweep.minimum_fuel_load_kg)});
    s.rows.push_back({"optimum_at_edge", sweep.optimum_at_edge});
    if (found) {
      s.rows.push_back({"cost of -5 % fuel, s", sensitivity["minus_5pct_cost_s"]});
      s.rows.push_back({"cost of +5 % fuel, s", sensitivity["plus_5pct_cost_s"]});
    }
    s.rows.push_back({"solves", static_cast<int>(sweep.points.size() + sweep.refinement.size())});
    s.rows.push_back({"wall_time_s", sweep.wall_time_s});
    report.tables.push_back(std::move(t));
    report.tables.push_back(std::move(s));
    add_maps_notes(race, report);
    report.notes.pop_back();  // the fuel load note: the sweep varies it
    for (const auto& w : sweep.warnings) report.notes.push_back("warning: " + w);
    if (sweep.optimum_at_edge)
      report.notes.push_back("the best fuel load is at an end of the range: widen it");
    write_plot(sweep_chart("Race time against fuel load (paper Fig. 13), " + base.track + ", " +
                               std::to_string(n) + " laps",
                           sweep),
               req.plot_file, f.plot, report);
    return report;
  });
}

// ---- mpc step ------------------------------------------------------------------------------

Report mpc_step(const MpcStepRequest& req) {
  const RaceFields& f = req.race.fields;
  return with_race_fields(f, [&] {
    const int n = race_laps(req.race);
    if (req.lap < 1 || req.lap > n)
      throw InputError(f.lap, "lap " + std::to_string(req.lap) + " does not exist",
                       "1.." + std::to_string(n));
    std::map<LapKind, std::string> why;
    const auto kinds = kinds_of(req.events, why);
    const ResolvedRace race = resolve_race(req.race, kinds, why);
    const engine::MpcMeasurement measured{req.lap, req.fuel_used_mj * 1e6, req.battery_mj * 1e6};
    check_fuel_remains(engine::mpc_problem(race.setup, req.events, measured), f.fuel_used_mj);
    const engine::MpcUpdate u = engine::mpc_update(race.setup, req.events, measured);

    Report report;
    report.document = start_document(race);
    report.document["lap"] = req.lap;
    report.document["measured"] = {{"fuel_used_mj", req.fuel_used_mj},
                                   {"battery_mj", req.battery_mj}};
    report.document["events"] = events_json(req.events);
    const std::string failure =
        solution_failure("MPC update (Problem 3) at lap " + std::to_string(req.lap), u.solution);
    report.document["ok"] = failure.empty();
    report.document["failure"] = failure;
    report.document["status"] = engine::race_status_name(u.solution.status);
    report.document["plan"] = solution_json(u.solution);
    add_maps_notes(race, report);
    if (!u.solution.ok()) {
      report.document["targets"] = nullptr;
      return report;
    }
    const double h = race.setup.h_lhv_j_per_kg;
    report.document["targets"] = {{"lap", req.lap},
                                  {"fuel_mj", u.allocation.fuel_j * kMj},
                                  {"battery_mj", u.allocation.battery_delta_j * kMj},
                                  {"fuel_kg", u.allocation.fuel_j / h}};
    const auto& first = u.solution.plan.laps.front();
    Table t{"lap " + std::to_string(req.lap) + " targets", {"quantity", "value"}, {}};
    t.rows.push_back({"fuel_mj (ΔE_f)", u.allocation.fuel_j * kMj});
    t.rows.push_back({"battery_mj (ΔE_b, + charges)", u.allocation.battery_delta_j * kMj});
    t.rows.push_back({"fuel_kg", u.allocation.fuel_j / h});
    t.rows.push_back({"lap_time_s (map)", first.lap_time_s});
    t.rows.push_back({"remaining_race_time_s (map)", u.solution.plan.race_time_s});
    t.rows.push_back({"fuel_left_at_flag_kg", u.solution.plan.fuel_left_kg});
    t.rows.push_back({"battery_at_flag_mj", u.solution.plan.final_battery_j * kMj});
    t.rows.push_back(
        {"solver", std::string(engine::race_status_name(u.solution.status)) + ", " +
                       std::to_string(u.solution.diagnostics.iterations) + " iterations, " +
                       fmt::format("{:.1f}", u.solution.diagnostics.wall_time_s * 1e3) + " ms"});
    report.tables.push_back(std::move(t));
    report.tables.push_back(plan_table(
        "plan for laps " + std::to_string(req.lap) + ".." + std::to_string(n), u.solution.plan));
    for (const auto& w : u.solution.plan.warnings) report.notes.push_back("warning: " + w);
    return report;
  });
}

// ---- mpc simulate --------------------------------------------------------------------------

engine::SimulationScenario default_scenario(const ResolvedRace& race) {
  return engine::overtake_scenario(race.setup);
}

Report simulate_mpc(const SimulateRequest& req) {
  const RaceFields& f = req.race.fields;
  return with_race_fields(f, [&] {
    const int n = race_laps(req.race);
    engine::SimulationScenario scenario;
    const bool by_default = !req.scenario;
    if (by_default) {
      if (n < engine::kOvertakeScenarioMinLaps)
        throw InputError(
            f.laps,
            "the default scenario (Fig. 14, scaled from 57 laps) needs at least " +
                std::to_string(engine::kOvertakeScenarioMinLaps) + " laps; give a scenario",
            ">= " + std::to_string(engine::kOvertakeScenarioMinLaps) + " laps or a scenario");
      scenario.pit_stops = engine::overtake_scenario_pit_stops(n);
    } else {
      scenario = *req.scenario;
    }
    std::map<LapKind, std::string> why;
    const auto kinds =
        kinds_of(engine::RaceEvents{scenario.pit_stops, scenario.safety_cars, {}}, why);
    const ResolvedRace race = resolve_race(req.race, kinds, why);
    if (by_default) scenario = default_scenario(race);
    const engine::SimulationResult r = engine::simulate_race(race.setup, scenario);

    Report report;
    report.document = start_document(race);
    json sc =
        events_json({scenario.pit_stops, scenario.safety_cars, scenario.overrides}, "overrides");
    sc["source"] = by_default ? "default (paper Fig. 14)" : "request";
    report.document["scenario"] = sc;
    report.document["completed"] = r.completed;
    std::string failure = r.completed ? std::string() : "simulation stopped: " + r.failure;
    if (r.completed && !r.non_causal_solution.ok())
      failure = solution_failure("non-causal plan (Problem 1)", r.non_causal_solution);
    report.document["mpc"] = plan_json(r.mpc);
    report.document["non_causal"] = plan_json(r.non_causal);
    report.document["non_causal"]["status"] =
        engine::race_status_name(r.non_causal_solution.status);
    report.document["race_time_difference_s"] =
        failure.empty() ? json(r.race_time_difference_s) : json();
    json steps = json::array();
    for (const auto& s : r.steps) {
      steps.push_back({{"lap", s.lap},
                       {"status", engine::race_status_name(s.status)},
                       {"mpc_fuel_mj", s.mpc.fuel_j * kMj},
                       {"mpc_battery_mj", s.mpc.battery_delta_j * kMj},
                       {"applied_fuel_mj", s.applied.fuel_j * kMj},
                       {"applied_battery_mj", s.applied.battery_delta_j * kMj},
                       {"overridden", s.overridden},
                       {"iterations", s.iterations},
                       {"wall_time_s", s.wall_time_s},
                       {"planned_race_time_s", s.planned_race_time_s}});
    }
    report.document["steps"] = steps;
    report.document["max_update_s"] = r.max_update_s;
    report.document["mean_update_s"] = r.mean_update_s;
    const bool compared =
        failure.empty() && r.comparison.lap_time_diff_s.size() == r.mpc.laps.size();
    if (compared) report.document["comparison"] = comparison_json(r.mpc, r.comparison);
    add_maps_notes(race, report);

    std::optional<PostEvalRun> post;
    if (req.post_evaluation.enabled && failure.empty()) {
      post = run_post_evaluation(race, req.post_evaluation, {&r.mpc, &r.non_causal});
      const auto sm = summarize_post_evaluation(post->request, post->result, 0);
      const auto sn = summarize_post_evaluation(post->request, post->result, 1);
      const bool both = std::isfinite(sm.race_time_s) && std::isfinite(sn.race_time_s);
      report.document["post_evaluation"] = {
          {"mpc", post_evaluation_json(post->request, post->result, 0)},
          {"non_causal", post_evaluation_json(post->request, post->result, 1)},
          {"race_time_difference_s", both ? json(sm.race_time_s - sn.race_time_s) : json()},
          {"failed", post->result.failed},
          {"wall_time_s", post->result.wall_time_s}};
      if (post->result.failed > 0)
        failure = "post-evaluation: " + std::to_string(post->result.failed) + " lap solves failed";
    }
    report.document["ok"] = failure.empty();
    report.document["failure"] = failure;

    Table laps{
        "MPC vs non-causal per lap (Δ := non-causal - MPC)",
        {"lap", "kind", "overridden", "mpc_fuel_mj", "mpc_battery_mj", "mpc_battery_start_mj",
         "mpc_lap_time_s", "nc_fuel_mj", "nc_battery_mj", "nc_battery_start_mj", "nc_lap_time_s",
         "delta_lap_time_s", "delta_race_time_s", "update_ms"},
        {}};
    for (std::size_t i = 0; i < r.mpc.laps.size(); ++i) {
      const auto& m = r.mpc.laps[i];
      std::vector<json> row{m.lap,
                            engine::lap_kind_name(m.kind),
                            i < r.steps.size() && r.steps[i].overridden,
                            m.fuel_j * kMj,
                            m.battery_delta_j * kMj,
                            m.battery_j * kMj,
                            m.lap_time_s};
      if (i < r.non_causal.laps.size()) {
        const auto& c = r.non_causal.laps[i];
        row.insert(row.end(),
                   {c.fuel_j * kMj, c.battery_delta_j * kMj, c.battery_j * kMj, c.lap_time_s});
      } else {
        row.insert(row.end(), {nullptr, nullptr, nullptr, nullptr});
      }
      if (compared) {
        row.push_back(r.comparison.lap_time_diff_s[i]);
        row.push_back(r.comparison.race_time_diff_s[i + 1]);
      } else {
        row.insert(row.end(), {nullptr, nullptr});
      }
      row.push_back(i < r.steps.size() ? json(r.steps[i].wall_time_s * 1e3) : json());
      laps.rows.push_back(std::move(row));
    }
    Table summary{"summary", {"quantity", "value"}, {}};
    summary.rows.push_back({"race_time_mpc_s (map)", r.mpc.race_time_s});
    summary.rows.push_back({"race_time_non_causal_s (map)", r.non_causal.race_time_s});
    summary.rows.push_back({"mpc_minus_non_causal_s", report.document["race_time_difference_s"]});
    if (post) {
      const json& d = report.document["post_evaluation"]["race_time_difference_s"];
      summary.rows.push_back({"mpc_minus_non_causal_s (lap solver)", d});
    }
    summary.rows.push_back({"max_update_ms", r.max_update_s * 1e3});
    summary.rows.push_back({"mean_update_ms", r.mean_update_s * 1e3});
    summary.rows.push_back({"completed", r.completed});
    report.tables.push_back(std::move(laps));
    report.tables.push_back(std::move(summary));
    for (const auto& w : r.mpc.warnings) report.notes.push_back("mpc: " + w);
    if (!failure.empty()) report.notes.push_back(failure);
    if (compared) {
      write_plot(simulation_chart("MPC vs non-causal (paper Fig. 14), " + req.race.track + ", " +
                                      std::to_string(n) + " laps",
                                  r, scenario),
                 req.plot_file, f.plot, report);
    }
    return report;
  });
}

std::string race_failure(const Report& report) {
  const auto& d = report.document;
  if (!d.is_object()) return "no report";
  if (d.contains("failure") && d["failure"].is_string()) return d["failure"].get<std::string>();
  return {};
}

}  // namespace pitwall::api
