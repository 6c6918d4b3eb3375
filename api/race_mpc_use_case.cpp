// pitwall mpc step | mpc simulate: the shrinking-horizon MPC (Problem 3), one update at a time
// or driven through a race scenario against the non-causal optimum (Fig. 14).
#include <map>
#include <string>

#include "api/race_common.hpp"
#include "api/race_presenters.hpp"
#include "api/race_use_cases.hpp"
#include "engine/model/error.hpp"
#include "engine/race/mpc.hpp"
#include "engine/race/overtake_scenario.hpp"

namespace pitwall::api {

using engine::InputError;
using engine::LapKind;

MpcStepResult compute_mpc_step(const MpcStepRequest& req) {
  const RaceFields& f = req.race.fields;
  return with_race_fields(f, [&] {
    const int n = race_laps(req.race);
    if (req.lap < 1 || req.lap > n)
      throw InputError(f.lap, "lap " + std::to_string(req.lap) + " does not exist",
                       "1.." + std::to_string(n));
    std::map<LapKind, std::string> why;
    const auto kinds = kinds_of(req.events, why);
    MpcStepResult r;
    r.race = resolve_race(req.race, kinds, why);
    r.lap = req.lap;
    r.fuel_used_mj = req.fuel_used_mj;
    r.battery_mj = req.battery_mj;
    r.events = req.events;
    const engine::MpcMeasurement measured{req.lap, req.fuel_used_mj * 1e6, req.battery_mj * 1e6};
    check_fuel_remains(engine::mpc_problem(r.race.setup, req.events, measured), f.fuel_used_mj);
    r.update = engine::mpc_update(r.race.setup, req.events, measured);
    return r;
  });
}

Report mpc_step(const MpcStepRequest& req) {
  return mpc_step_report(compute_mpc_step(req));
}

engine::SimulationScenario default_scenario(const ResolvedRace& race) {
  return engine::overtake_scenario(race.setup);
}

SimulateResult compute_simulation(const SimulateRequest& req) {
  const RaceFields& f = req.race.fields;
  return with_race_fields(f, [&] {
    const int n = race_laps(req.race);
    SimulateResult r;
    r.default_scenario = !req.scenario;
    if (r.default_scenario) {
      if (n < engine::kOvertakeScenarioMinLaps)
        throw InputError(
            f.laps,
            "the default scenario (Fig. 14, scaled from 57 laps) needs at least " +
                std::to_string(engine::kOvertakeScenarioMinLaps) + " laps; give a scenario",
            ">= " + std::to_string(engine::kOvertakeScenarioMinLaps) + " laps or a scenario");
      r.scenario.pit_stops = engine::overtake_scenario_pit_stops(n);
    } else {
      r.scenario = *req.scenario;
    }
    std::map<LapKind, std::string> why;
    const auto kinds = kinds_of(
        engine::RaceEvents{r.scenario.pit_stops, r.scenario.safety_cars, {}, r.scenario.overtakes},
        why);
    r.race = resolve_race(req.race, kinds, why);
    if (r.default_scenario) r.scenario = default_scenario(r.race);
    r.run = engine::simulate_race(r.race.setup, r.scenario);
    if (req.post_evaluation.enabled && r.both_driven())
      r.post = run_post_evaluation(r.race, req.post_evaluation, {&r.run.mpc, &r.run.non_causal});
    return r;
  });
}

Report simulate_mpc(const SimulateRequest& req) {
  const SimulateResult result = compute_simulation(req);
  Report report = simulate_report(result);
  write_simulation_plot(result, req.plot_file, report);
  return report;
}

}  // namespace pitwall::api
