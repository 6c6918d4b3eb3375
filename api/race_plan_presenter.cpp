// pitwall plan's report: the optimal and heuristic plans lap by lap, their differences
// (Δ := heuristic - optimal, Fig. 12) and, post-evaluated, the lap solver's race times.
#include <fmt/format.h>
#include <cmath>

#include "api/race_plots.hpp"
#include "api/race_presenters.hpp"
#include "api/race_report.hpp"
#include "api/table_view.hpp"

namespace pitwall::api {
namespace {

using nlohmann::json;

constexpr double kMj = 1e-6;

// The plans' totals, heuristic - optimal (the summary table's last column).
json totals_difference(const engine::RacePlan& o, const engine::RacePlan& h) {
  return {
      {"race_time_diff_s", finite_or_null(h.race_time_s - o.race_time_s)},
      {"fuel_diff_mj", finite_or_null(h.fuel_energy_j * kMj - o.fuel_energy_j * kMj)},
      {"fuel_left_diff_kg", finite_or_null(h.fuel_left_kg - o.fuel_left_kg)},
      {"battery_end_diff_mj", finite_or_null(h.final_battery_j * kMj - o.final_battery_j * kMj)},
      {"mass_end_diff_kg", finite_or_null(h.final_mass_kg - o.final_mass_kg)}};
}

json post_evaluation_document(const PostEvalRun& post) {
  const auto so = summarize_post_evaluation(post.request, post.result, 0);
  const auto sh = summarize_post_evaluation(post.request, post.result, 1);
  const bool both = std::isfinite(so.race_time_s) && std::isfinite(sh.race_time_s);
  return {{"optimal", post_evaluation_json(post.request, post.result, 0)},
          {"heuristic", post_evaluation_json(post.request, post.result, 1)},
          {"gain_s", both ? json(sh.race_time_s - so.race_time_s) : json()},
          {"failed", post.result.failed},
          {"workers", post.result.workers},
          {"chains", post.result.chains},
          {"wall_time_s", post.result.wall_time_s}};
}

Table laps_table(const json& d, bool post) {
  std::vector<Column> columns = {
      {"lap", at("/optimal/laps/{i}/lap")},
      {"kind", at("/optimal/laps/{i}/kind")},
      {"optimal_fuel_mj", at("/optimal/laps/{i}/fuel_mj")},
      {"optimal_battery_mj", at("/optimal/laps/{i}/battery_mj")},
      {"optimal_battery_start_mj", at("/optimal/laps/{i}/battery_start_mj")},
      {"optimal_mass_kg", at("/optimal/laps/{i}/mass_kg")},
      {"optimal_lap_time_s", at("/optimal/laps/{i}/lap_time_s")},
      {"heuristic_fuel_mj", at("/heuristic/laps/{i}/fuel_mj")},
      {"heuristic_battery_mj", at("/heuristic/laps/{i}/battery_mj")},
      {"heuristic_battery_start_mj", at("/heuristic/laps/{i}/battery_start_mj")},
      {"heuristic_mass_kg", at("/heuristic/laps/{i}/mass_kg")},
      {"heuristic_lap_time_s", at("/heuristic/laps/{i}/lap_time_s")},
      {"lap_time_diff_s", at("/comparison/laps/{i}/lap_time_diff_s")},
      {"race_time_diff_s", at("/comparison/laps/{i}/race_time_diff_s")},
  };
  if (post) {
    columns.push_back(
        {"optimal_solver_lap_time_s", at("/post_evaluation/optimal/laps/{i}/solver_lap_time_s")});
    columns.push_back({"heuristic_solver_lap_time_s",
                       at("/post_evaluation/heuristic/laps/{i}/solver_lap_time_s")});
  }
  Table t = array_view("optimal vs heuristic per lap (Δ := heuristic - optimal)", d,
                       "/optimal/laps", columns);
  t.name = "laps";
  // The optimal plan and what it gains lap by lap (post-evaluated: its map lap times against
  // the lap solver's); the heuristic's allocation is the same every lap (eq. 69), so --wide
  // shows it.
  t.brief = {"lap",
             "kind",
             "optimal_fuel_mj",
             "optimal_battery_mj",
             "optimal_lap_time_s",
             post ? "optimal_solver_lap_time_s" : "heuristic_lap_time_s",
             "race_time_diff_s"};
  return t;
}

Table summary_table(const json& d, bool post) {
  auto row3 = [](const std::string& q, const std::string& key, const std::string& diff) {
    return std::vector<Cell>{text(q), at("/optimal/" + key), at("/heuristic/" + key),
                             at("/comparison/totals/" + diff)};
  };
  std::vector<std::vector<Cell>> rows = {
      row3("race_time_s (map)", "race_time_s", "race_time_diff_s"),
      row3("fuel_mj", "fuel_mj", "fuel_diff_mj"),
      row3("fuel_left_kg", "fuel_left_kg", "fuel_left_diff_kg"),
      row3("battery_end_mj", "battery_end_mj", "battery_end_diff_mj"),
      row3("mass_end_kg", "mass_end_kg", "mass_end_diff_kg"),
  };
  if (post) {
    rows.push_back({text("race_time_s (lap solver)"), at("/post_evaluation/optimal/race_time_s"),
                    at("/post_evaluation/heuristic/race_time_s"), at("/post_evaluation/gain_s")});
    rows.push_back({text("map_error_race_s (map - solver)"),
                    at("/post_evaluation/optimal/race_time_error_s"),
                    at("/post_evaluation/heuristic/race_time_error_s"), text(nullptr)});
    rows.push_back({text("map_error_max_abs_lap_s"), at("/post_evaluation/optimal/max_abs_error_s"),
                    at("/post_evaluation/heuristic/max_abs_error_s"), text(nullptr)});
  }
  rows.push_back(
      {text("solver"), at("/optimal/diagnostics/summary"), at("/heuristic_rule"), text(nullptr)});
  Table t = rows_view("race summary", d,
                      {"quantity", "optimal", "heuristic", "heuristic_minus_optimal"}, rows);
  t.name = "summary";
  return t;
}

}  // namespace

Report plan_report(const PlanResult& r) {
  Report report;
  json& d = report.document;
  d = r.race.header;
  json pits = json::array();
  for (const auto& p : r.events.pit_stops) pits.push_back(p.in_lap);
  d["pit_laps"] = pits;
  d["optimal"] = solution_json(r.optimal);
  d["heuristic"] = plan_json(r.heuristic);
  d["heuristic_rule"] = engine::heuristic_rule_name(r.heuristic_rule);
  const std::string failure = solution_failure("optimal plan (Problem 1)", r.optimal);
  d["ok"] = failure.empty();
  d["failure"] = failure;
  add_race_notes(r.race, report);
  if (!r.comparison) {
    d["gain_s"] = nullptr;
    report.tables.push_back(plan_table("heuristic plan, map lap times", d, "/heuristic"));
    report.tables.back().name = "heuristic";
    return report;
  }
  const engine::PlanComparison& diff = *r.comparison;
  d["gain_s"] = diff.total_s;
  d["comparison"] = comparison_json(r.optimal.plan, diff);
  d["comparison"]["totals"] = totals_difference(r.optimal.plan, r.heuristic);
  if (r.post) {
    d["post_evaluation"] = post_evaluation_document(*r.post);
    if (r.post->result.failed > 0) {
      d["ok"] = false;
      d["failure"] = "post-evaluation: " + std::to_string(r.post->result.failed) +
                     " lap solves failed (see post_evaluation.*.laps)";
    }
  }

  report.tables.push_back(laps_table(d, r.post.has_value()));
  report.tables.push_back(summary_table(d, r.post.has_value()));
  report.notes.push_back("race-time gain of the optimal plan over the heuristic: " +
                         fmt::format("{:.3f}", diff.total_s) + " s (map lap times)");
  if (r.post) {
    const json& g = d["post_evaluation"]["gain_s"];
    report.notes.push_back("race-time gain re-solved with the lap solver: " +
                           (g.is_number() ? fmt::format("{:.3f}", g.get<double>()) + " s" : "-"));
  }
  for (const auto& w : r.optimal.plan.warnings) report.notes.push_back("optimal: " + w);
  for (const auto& w : r.heuristic.warnings) report.notes.push_back("heuristic: " + w);
  return report;
}

void write_plan_plot(const PlanResult& r, const std::string& file, Report& report) {
  // Fig. 12 shows the differences: only a plan that was found has them.
  if (file.empty() || !r.comparison) return;
  const RaceBase& base = r.race.base;
  write_plot(plan_chart("Optimal vs heuristic energy allocation (paper Fig. 12), " + base.track +
                            ", " + std::to_string(r.race.setup.laps) + " laps",
                        r.optimal.plan, r.heuristic, *r.comparison, r.pit_laps),
             file, base.fields.plot, report);
}

}  // namespace pitwall::api
