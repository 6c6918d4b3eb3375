// The MPC's reports: one step's targets and plan for laps k..N (pitwall mpc step), and a
// simulated race against the non-causal optimum, Δ := non-causal - MPC (Fig. 14; pitwall mpc
// simulate).
#include <cmath>

#include "api/race_plots.hpp"
#include "api/race_presenters.hpp"
#include "api/race_report.hpp"
#include "api/table_view.hpp"

namespace pitwall::api {
namespace {

using nlohmann::json;

constexpr double kMj = 1e-6;

json step_json(const engine::MpcStep& s) {
  return {{"lap", s.lap},
          {"status", engine::race_status_name(s.status)},
          {"mpc_fuel_mj", s.mpc.fuel_j * kMj},
          {"mpc_battery_mj", s.mpc.battery_delta_j * kMj},
          {"applied_fuel_mj", s.applied.fuel_j * kMj},
          {"applied_battery_mj", s.applied.battery_delta_j * kMj},
          {"overridden", s.overridden},
          {"iterations", s.iterations},
          {"wall_time_s", s.wall_time_s},
          {"update_ms", s.wall_time_s * 1e3},
          {"planned_race_time_s", s.planned_race_time_s}};
}

json post_evaluation_document(const PostEvalRun& post) {
  const auto sm = summarize_post_evaluation(post.request, post.result, 0);
  const auto sn = summarize_post_evaluation(post.request, post.result, 1);
  const bool both = std::isfinite(sm.race_time_s) && std::isfinite(sn.race_time_s);
  return {{"mpc", post_evaluation_json(post.request, post.result, 0)},
          {"non_causal", post_evaluation_json(post.request, post.result, 1)},
          {"race_time_difference_s", both ? json(sm.race_time_s - sn.race_time_s) : json()},
          {"failed", post.result.failed},
          {"wall_time_s", post.result.wall_time_s}};
}

// Fig. 14 compares the races lap by lap: both driven, and the laps paired.
bool compared(const SimulateResult& r) {
  return r.both_driven() && r.run.comparison.lap_time_diff_s.size() == r.run.mpc.laps.size();
}

}  // namespace

Report mpc_step_report(const MpcStepResult& r) {
  const engine::RaceSolution& solution = r.update.solution;
  Report report;
  json& d = report.document;
  d = r.race.header;
  d["lap"] = r.lap;
  d["measured"] = {{"fuel_used_mj", r.fuel_used_mj}, {"battery_mj", r.battery_mj}};
  d["events"] = events_json(r.events);
  const std::string failure =
      solution_failure("MPC update (Problem 3) at lap " + std::to_string(r.lap), solution);
  d["ok"] = failure.empty();
  d["failure"] = failure;
  d["status"] = engine::race_status_name(solution.status);
  d["plan"] = solution_json(solution);
  add_race_notes(r.race, report);
  if (!solution.ok()) {
    d["targets"] = nullptr;
    return report;
  }
  const double h = r.race.setup.h_lhv_j_per_kg;
  d["targets"] = {{"lap", r.lap},
                  {"fuel_mj", r.update.allocation.fuel_j * kMj},
                  {"battery_mj", r.update.allocation.battery_delta_j * kMj},
                  {"fuel_kg", r.update.allocation.fuel_j / h}};
  report.tables.push_back(
      rows_view("lap " + std::to_string(r.lap) + " targets", d, {"quantity", "value"},
                {{text("fuel_mj (ΔE_f)"), at("/targets/fuel_mj")},
                 {text("battery_mj (ΔE_b, + charges)"), at("/targets/battery_mj")},
                 {text("fuel_kg"), at("/targets/fuel_kg")},
                 {text("lap_time_s (map)"), at("/plan/laps/0/lap_time_s")},
                 {text("remaining_race_time_s (map)"), at("/plan/race_time_s")},
                 {text("fuel_left_at_flag_kg"), at("/plan/fuel_left_kg")},
                 {text("battery_at_flag_mj"), at("/plan/battery_end_mj")},
                 {text("solver"), at("/plan/diagnostics/summary")}}));
  report.tables.back().name = "targets";
  report.tables.push_back(plan_table(
      "plan for laps " + std::to_string(r.lap) + ".." + std::to_string(r.race.setup.laps), d,
      "/plan"));
  for (const auto& w : solution.plan.warnings) report.notes.push_back("warning: " + w);
  return report;
}

Report simulate_report(const SimulateResult& r) {
  const engine::SimulationResult& run = r.run;
  Report report;
  json& d = report.document;
  d = r.race.header;
  json sc = events_json(
      {r.scenario.pit_stops, r.scenario.safety_cars, r.scenario.overrides, r.scenario.overtakes},
      "overrides");
  sc["source"] = r.default_scenario ? "default (paper Fig. 14)" : "request";
  d["scenario"] = sc;
  d["completed"] = run.completed;
  std::string failure = run.completed ? std::string() : "simulation stopped: " + run.failure;
  if (run.completed && !run.non_causal_solution.ok())
    failure = solution_failure("non-causal plan (Problem 1)", run.non_causal_solution);
  d["mpc"] = plan_json(run.mpc);
  d["non_causal"] = plan_json(run.non_causal);
  d["non_causal"]["status"] = engine::race_status_name(run.non_causal_solution.status);
  d["race_time_difference_s"] = failure.empty() ? json(run.race_time_difference_s) : json();
  json steps = json::array();
  for (const auto& s : run.steps) steps.push_back(step_json(s));
  d["steps"] = steps;
  d["max_update_s"] = run.max_update_s;
  d["mean_update_s"] = run.mean_update_s;
  d["max_update_ms"] = run.max_update_s * 1e3;
  d["mean_update_ms"] = run.mean_update_s * 1e3;
  if (compared(r)) d["comparison"] = comparison_json(run.mpc, run.comparison);
  add_race_notes(r.race, report);
  if (r.post) {
    d["post_evaluation"] = post_evaluation_document(*r.post);
    if (r.post->result.failed > 0)
      failure = "post-evaluation: " + std::to_string(r.post->result.failed) + " lap solves failed";
  }
  d["ok"] = failure.empty();
  d["failure"] = failure;

  report.tables.push_back(
      array_view("MPC vs non-causal per lap (Δ := non-causal - MPC)", d, "/mpc/laps",
                 {{"lap", at("/mpc/laps/{i}/lap")},
                  {"kind", at("/mpc/laps/{i}/kind")},
                  {"overridden", at("/steps/{i}/overridden")},
                  {"mpc_fuel_mj", at("/mpc/laps/{i}/fuel_mj")},
                  {"mpc_battery_mj", at("/mpc/laps/{i}/battery_mj")},
                  {"mpc_battery_start_mj", at("/mpc/laps/{i}/battery_start_mj")},
                  {"mpc_lap_time_s", at("/mpc/laps/{i}/lap_time_s")},
                  {"non_causal_fuel_mj", at("/non_causal/laps/{i}/fuel_mj")},
                  {"non_causal_battery_mj", at("/non_causal/laps/{i}/battery_mj")},
                  {"non_causal_battery_start_mj", at("/non_causal/laps/{i}/battery_start_mj")},
                  {"non_causal_lap_time_s", at("/non_causal/laps/{i}/lap_time_s")},
                  {"lap_time_diff_s", at("/comparison/laps/{i}/lap_time_diff_s")},
                  {"race_time_diff_s", at("/comparison/laps/{i}/race_time_diff_s")},
                  {"update_ms", at("/steps/{i}/update_ms")}}));
  report.tables.back().name = "laps";
  // What the MPC did and what it cost against the non-causal optimum; --wide shows the rest.
  report.tables.back().brief = {"lap",
                                "kind",
                                "mpc_fuel_mj",
                                "mpc_battery_mj",
                                "mpc_lap_time_s",
                                "non_causal_lap_time_s",
                                "race_time_diff_s",
                                "update_ms"};
  std::vector<std::vector<Cell>> rows = {
      {text("race_time_mpc_s (map)"), at("/mpc/race_time_s")},
      {text("race_time_non_causal_s (map)"), at("/non_causal/race_time_s")},
      {text("mpc_minus_non_causal_s"), at("/race_time_difference_s")},
  };
  if (r.post) {
    rows.push_back({text("mpc_minus_non_causal_s (lap solver)"),
                    at("/post_evaluation/race_time_difference_s")});
  }
  rows.push_back({text("max_update_ms"), at("/max_update_ms")});
  rows.push_back({text("mean_update_ms"), at("/mean_update_ms")});
  rows.push_back({text("completed"), at("/completed")});
  report.tables.push_back(rows_view("summary", d, {"quantity", "value"}, rows));
  report.tables.back().name = "summary";

  for (const auto& w : run.mpc.warnings) report.notes.push_back("mpc: " + w);
  if (!failure.empty()) report.notes.push_back(failure);
  return report;
}

void write_simulation_plot(const SimulateResult& r, const std::string& file, Report& report) {
  if (file.empty() || !compared(r)) return;
  const RaceBase& base = r.race.base;
  write_plot(simulation_chart("MPC vs non-causal (paper Fig. 14), " + base.track + ", " +
                                  std::to_string(r.race.setup.laps) + " laps",
                              r.run, r.scenario),
             file, base.fields.plot, report);
}

}  // namespace pitwall::api
