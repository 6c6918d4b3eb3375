// pitwall plan: the optimal race plan (Problem 1) against the heuristic (69, or its 2026
// form: heuristic_rule_of), Fig. 12.
#include <map>
#include <string>

#include "api/race_common.hpp"
#include "api/race_presenters.hpp"
#include "api/race_use_cases.hpp"
#include "engine/race/race_plan.hpp"
#include "engine/race/race_solver.hpp"

namespace pitwall::api {

PlanResult compute_plan(const PlanRequest& req) {
  const RaceFields& f = req.race.fields;
  return with_race_fields(f, [&] {
    PlanResult r;
    const int n = race_laps(req.race);
    r.events.pit_stops = pit_stops(req.pit_laps, n, f.pit_laps);
    r.pit_laps = req.pit_laps;
    std::map<engine::LapKind, std::string> why;
    const auto kinds = kinds_of(r.events, why);
    r.race = resolve_race(req.race, kinds, why);
    const engine::RaceProblem problem = engine::race_problem(r.race.setup, r.events);
    check_fuel_lasts(problem, f.fuel_kg);

    r.optimal = engine::solve_race(problem);
    r.heuristic_rule = req.heuristic.value_or(heuristic_rule_of(r.race.rules));
    r.heuristic = engine::heuristic_plan(problem, r.heuristic_rule);
    if (!r.optimal.ok()) return r;
    // Δ := heuristic - optimal, as in Fig. 12.
    r.comparison = engine::compare_plans(r.optimal.plan, r.heuristic);
    if (req.post_evaluation.enabled)
      r.post = run_post_evaluation(r.race, req.post_evaluation, {&r.optimal.plan, &r.heuristic});
    return r;
  });
}

Report plan_race(const PlanRequest& req) {
  const PlanResult result = compute_plan(req);
  Report report = plan_report(result);
  write_plan_plot(result, req.plot_file, report);
  return report;
}

}  // namespace pitwall::api
