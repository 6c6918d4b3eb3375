// pitwall race direct: the full-race NLP (engine/race_direct) against Problem 1 on the maps,
// on the race the plan resolves (track, car, rules, fuel load, battery), Fig. 11.
#include "api/race_direct_use_case.hpp"

#include <cmath>

#include <fmt/format.h>

#include "api/post_evaluation.hpp"
#include "api/race_common.hpp"
#include "api/race_report.hpp"
#include "api/race_results.hpp"
#include "api/svg_plot.hpp"
#include "api/track_io.hpp"
#include "engine/race/race_solver.hpp"

namespace pitwall::api {
namespace {

using nlohmann::json;
constexpr double kMj = 1e-6;

engine::DirectRaceProblem direct_problem(const ResolvedRace& race, const engine::RaceEvents& events,
                                         double step_m) {
  engine::DirectRaceProblem p;
  p.track = resolve_track(race.base.track, step_m, race.base.fields.track);
  p.car = race.car;
  p.rules = race.rules;
  p.laps = race.setup.laps;
  p.fuel_load_kg = race.setup.fuel_load_kg;
  p.car_mass_kg = race.setup.car_mass_kg;
  p.final_fuel_min_kg = race.setup.final_fuel_min_kg;
  p.initial_battery_j = race.setup.initial_battery_j;
  p.final_battery_min_j = race.setup.final_battery_min_j;
  for (const engine::PitStop& stop : events.pit_stops) p.pit_in_laps.push_back(stop.in_lap);
  return p;
}

json direct_json(const engine::DirectRaceSolution& s, double step_m,
                 engine::DirectRaceOptions::MassModel model) {
  json laps = json::array();
  for (const engine::DirectRaceLap& l : s.laps)
    laps.push_back({{"lap", l.lap},
                    {"kind", l.pit == engine::PitVariant::kInLap    ? "in_lap"
                             : l.pit == engine::PitVariant::kOutLap ? "out_lap"
                                                                    : "normal"},
                    {"lap_time_s", l.lap_time_s},
                    {"fuel_mj", l.fuel_j * kMj},
                    {"battery_mj", l.battery_delta_j * kMj},
                    {"battery_start_mj", l.battery_init_j * kMj},
                    {"mass_kg", l.mass_kg},
                    {"es_to_k_mj", l.es_to_k_j * kMj},
                    {"k_to_es_mj", l.k_to_es_j * kMj}});
  return {{"status", engine::to_string(s.status)},
          {"reason", s.reason},
          {"race_time_s", s.converged() ? json(s.race_time_s) : json()},
          {"step_m", step_m},
          {"mass_model", mass_model_name(model)},
          {"nodes", s.nodes},
          {"variables", s.variables},
          {"constraints", s.constraints},
          {"nlp_iterations", s.nlp_iterations},
          {"mass_iterations", s.mass_iterations},
          {"mass_residual_kg", s.mass_residual_kg},
          {"wall_time_s", s.wall_time_s},
          {"warnings", s.warnings},
          {"laps", laps}};
}

svg::Chart fig11_chart(const std::string& title, const engine::RacePlan& plan,
                       const engine::DirectRaceSolution& direct,
                       const std::vector<double>& resolved) {
  svg::Chart c;
  c.title = title;
  c.x_label = "lap";
  std::vector<double> x, pf, df, pb, db, dt;
  for (std::size_t i = 0; i < plan.laps.size() && i < direct.laps.size(); ++i) {
    x.push_back(plan.laps[i].lap);
    pf.push_back(plan.laps[i].fuel_j * kMj);
    df.push_back(direct.laps[i].fuel_j * kMj);
    pb.push_back(plan.laps[i].battery_delta_j * kMj);
    db.push_back(direct.laps[i].battery_delta_j * kMj);
    dt.push_back(i < resolved.size() ? resolved[i] - direct.laps[i].lap_time_s
                                     : std::numeric_limits<double>::quiet_NaN());
  }
  auto panel = [](std::string label, std::vector<svg::Series> series, bool zero) {
    svg::Panel p;
    p.y_label = std::move(label);
    p.series = std::move(series);
    if (zero) p.h_lines = {0.0};
    return p;
  };
  c.panels.push_back(panel(
      "ΔE_f [MJ]",
      {{"Problem 1 on the maps", x, pf, "#1f77b4"}, {"full-race NLP", x, df, "#d62728", true}},
      false));
  c.panels.push_back(
      panel("ΔE_b [MJ]",
            {{"Problem 1", x, pb, "#1f77b4"}, {"full-race NLP", x, db, "#d62728", true}}, true));
  c.panels.push_back(
      panel("ΔT_lap [s]", {{"Problem 1 re-solved - full-race NLP", x, dt, "#2ca02c"}}, true));
  return c;
}

}  // namespace

Report race_direct(const DirectRaceRequest& req,
                   const std::function<void(const engine::DirectRaceProgress&)>& progress) {
  std::vector<engine::FieldProblem> problems;
  if (req.direct_step_m && !(std::isfinite(*req.direct_step_m) && *req.direct_step_m > 0.5 &&
                             *req.direct_step_m <= 50.0))
    problems.push_back({req.direct_step_field, "is out of range", "0.5 < step <= 50 m"});
  if (!(std::isfinite(req.time_limit_s) && req.time_limit_s > 0.0 && req.time_limit_s <= 86400.0))
    problems.push_back({req.time_limit_field, "is out of range", "0 < time limit <= 86400 s"});
  if (!problems.empty()) throw engine::InputError(problems);
  return with_race_fields(req.race.fields, [&] {
    // Problem 1 on the maps resolves the race (and is the comparison).
    PlanRequest plan_req;
    plan_req.race = req.race;
    plan_req.pit_laps = req.pit_laps;
    const PlanResult plan = compute_plan(plan_req);
    const ResolvedRace& race = plan.race;

    const double map_step_m = lap_setup_for(race, engine::LapKind::kNormal).track.step_m;
    const double step_m = req.direct_step_m.value_or(map_step_m);
    engine::DirectRaceOptions options;
    options.lap.max_cpu_time_s = req.time_limit_s;
    options.lap.max_iterations = 3000;
    options.mass_model = req.mass_model;
    const engine::DirectRaceSolution direct =
        engine::solve_race_direct(direct_problem(race, plan.events, step_m), options, progress);

    std::optional<PostEvalRun> post;
    if (req.post_evaluation.enabled && plan.optimal.ok())
      post = run_post_evaluation(race, req.post_evaluation, {&plan.optimal.plan});
    std::vector<double> resolved;  // Problem 1's laps re-solved, s (NaN: failed)
    double resolved_race_s = std::numeric_limits<double>::quiet_NaN();
    if (post) {
      const PostEvalSummary sum = summarize_post_evaluation(post->request, post->result, 0);
      resolved_race_s = sum.race_time_s;
      for (const auto& l : post->result.laps) resolved.push_back(l.lap_time_s);
    }

    Report report;
    json& d = report.document;
    d = race.header;
    d["direct"] = direct_json(direct, step_m, req.mass_model);
    d["problem1"] = solution_json(plan.optimal);
    d["problem1_resolved"] = post ? post_evaluation_json(post->request, post->result, 0) : json();
    const bool ok = direct.converged() && plan.optimal.ok();
    json cmp = json::object();
    json laps = json::array();
    if (ok) {
      const double t = direct.race_time_s;
      cmp["map_race_time_s"] = plan.optimal.plan.race_time_s;
      cmp["resolved_race_time_s"] = finite_or_null(resolved_race_s);
      cmp["direct_race_time_s"] = t;
      cmp["map_minus_direct_s"] = plan.optimal.plan.race_time_s - t;
      cmp["resolved_minus_direct_s"] = finite_or_null(resolved_race_s - t);
      for (std::size_t i = 0; i < direct.laps.size() && i < plan.optimal.plan.laps.size(); ++i) {
        const engine::PlanLap& a = plan.optimal.plan.laps[i];
        const engine::DirectRaceLap& b = direct.laps[i];
        laps.push_back(
            {{"lap", b.lap},
             {"fuel_diff_mj", (a.fuel_j - b.fuel_j) * kMj},
             {"battery_diff_mj", (a.battery_delta_j - b.battery_delta_j) * kMj},
             {"mass_diff_kg", a.mass_kg - b.mass_kg},
             {"map_lap_time_s", a.lap_time_s},
             {"resolved_lap_time_s", i < resolved.size() ? finite_or_null(resolved[i]) : json()},
             {"direct_lap_time_s", b.lap_time_s},
             {"lap_time_diff_s",
              i < resolved.size() ? finite_or_null(resolved[i] - b.lap_time_s) : json()}});
      }
    }
    cmp["laps"] = laps;
    d["comparison"] = cmp;
    d["ok"] = ok;
    d["failure"] = ok                   ? std::string()
                   : !plan.optimal.ok() ? solution_failure("problem 1", plan.optimal)
                                        : "full-race NLP: " + direct.reason;

    Table summary{"race time: Problem 1 against the full-race NLP", {"quantity", "value"}, {}};
    auto row = [&](const char* name, const json& v) { summary.rows.push_back({name, v}); };
    row("Problem 1 on the maps, s",
        plan.optimal.ok() ? json(plan.optimal.plan.race_time_s) : json());
    row("Problem 1 re-solved lap by lap, s", finite_or_null(resolved_race_s));
    row("full-race NLP, s", direct.converged() ? json(direct.race_time_s) : json());
    row("re-solved - full-race, s", cmp.value("resolved_minus_direct_s", json()));
    row("full-race NLP: grid step, m", step_m);
    row("full-race NLP: nodes", direct.nodes);
    row("full-race NLP: Ipopt iterations", direct.nlp_iterations);
    row("full-race NLP: mass iterations", direct.mass_iterations);
    row("full-race NLP: wall time, s", direct.wall_time_s);
    Table per_lap{
        "per lap: Problem 1 (maps; re-solved) and the full-race NLP",
        {"lap", "p1_fuel_mj", "direct_fuel_mj", "p1_battery_mj", "direct_battery_mj", "p1_mass_kg",
         "direct_mass_kg", "p1_map_lap_time_s", "p1_resolved_lap_time_s", "direct_lap_time_s"},
        {}};
    for (std::size_t i = 0; i < direct.laps.size() && i < plan.optimal.plan.laps.size(); ++i) {
      const engine::PlanLap& a = plan.optimal.plan.laps[i];
      const engine::DirectRaceLap& b = direct.laps[i];
      per_lap.rows.push_back({b.lap, a.fuel_j * kMj, b.fuel_j * kMj, a.battery_delta_j * kMj,
                              b.battery_delta_j * kMj, a.mass_kg, b.mass_kg, a.lap_time_s,
                              i < resolved.size() ? finite_or_null(resolved[i]) : json(),
                              b.lap_time_s});
    }
    per_lap.name = "laps";
    per_lap.brief = {"lap",
                     "p1_fuel_mj",
                     "direct_fuel_mj",
                     "p1_battery_mj",
                     "direct_battery_mj",
                     "p1_resolved_lap_time_s",
                     "direct_lap_time_s"};
    report.tables.push_back(per_lap);  // the main table, as plan's
    summary.name = "summary";
    report.tables.push_back(summary);
    add_race_notes(race, report);
    for (const auto& w : direct.warnings) report.notes.push_back("warning: " + w);
    if (std::abs(step_m - map_step_m) > 1e-9)
      report.notes.push_back(fmt::format(
          "the full-race NLP's grid ({:g} m) is not the map's ({:g} m): its laps are not the "
          "laps Problem 1's plan is re-solved on",
          step_m, map_step_m));
    if (!post)
      report.notes.push_back(
          "Problem 1 was not re-solved lap by lap (--post-evaluate): its race time is the maps'");
    if (ok && !req.plot_file.empty())
      write_plot(fig11_chart("Problem 1 against the full-race NLP (paper Fig. 11), " +
                                 race.base.track + ", " + std::to_string(race.setup.laps) + " laps",
                             plan.optimal.plan, direct, resolved),
                 req.plot_file, req.race.fields.plot, report);
    return report;
  });
}

engine::DirectRaceOptions::MassModel parse_mass_model(const std::string& text,
                                                      const std::string& field) {
  using M = engine::DirectRaceOptions::MassModel;
  if (text == "continuous") return M::kContinuous;
  if (text == "lap-start") return M::kLapStart;
  throw engine::InputError(field, "is '" + text + "'", "continuous | lap-start");
}

const char* mass_model_name(engine::DirectRaceOptions::MassModel model) {
  return model == engine::DirectRaceOptions::MassModel::kLapStart ? "lap-start" : "continuous";
}

json direct_race_progress_json(const engine::DirectRaceProgress& p) {
  json j = {{"iteration", p.iteration},
            {"iteration_done", p.iteration_done},
            {"nlp_iterations", p.nlp_iterations},
            {"wall_time_s", p.wall_time_s}};
  if (p.iteration_done) {
    j["race_time_s"] = p.race_time_s;
    j["mass_change_kg"] = p.mass_change_kg;
  } else {
    j["nlp_iteration"] = p.nlp_iteration;
    j["objective_s"] = p.objective_s;
    j["inf_pr"] = p.inf_pr;
    j["inf_du"] = p.inf_du;
    j["mu"] = p.mu;
  }
  return j;
}

std::string race_direct_failure(const Report& report) {
  return race_failure(report);
}

}  // namespace pitwall::api
