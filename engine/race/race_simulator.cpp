#include "engine/race/race_simulator.hpp"

#include <algorithm>

#include "engine/model/error.hpp"
#include "engine/race/race_bounds.hpp"

namespace pitwall::engine {

PlantResult map_plant(const PlantLap& lap) {
  return {lap.model->lap_time_s(lap.input), lap.input.fuel_j, lap.input.battery_delta_j};
}

namespace {

double snap(double v, double lo, double hi) {
  constexpr double kRoundOffJ = 1.0;
  if (v < lo && v > lo - kRoundOffJ) return lo;
  if (v > hi && v < hi + kRoundOffJ) return hi;
  return v;
}

RaceEvents all_events(const SimulationScenario& sc) {
  return {sc.pit_stops, sc.safety_cars, sc.overrides, sc.overtakes};
}

// The events the controller knows at the start of lap k.
RaceEvents known_at(const SimulationScenario& sc, int k) {
  RaceEvents e;
  for (const PitStop& p : sc.pit_stops)
    if (p.in_lap <= k) e.pit_stops.push_back(p);
  for (const SafetyCar& s : sc.safety_cars)
    if (s.first_lap <= k) e.safety_cars.push_back(s);
  for (const Overtake& o : sc.overtakes)
    if (o.first_lap <= k) e.overtakes.push_back(o);
  return e;
}

// Drives allocations through the plant from the race start; the plan of the laps as driven.
RacePlan drive(const RaceProblem& full, const std::vector<Allocation>& alloc, const Plant& plant,
               std::vector<Allocation>* realised) {
  const int n = full.lap_count();
  std::vector<race::PlanState> states(n + 1);
  std::vector<Allocation> used(n);
  std::vector<double> times(n);
  states[0] = {full.initial_fuel_used_j, full.initial_battery_or_full_j(), full.initial_mass_kg()};
  for (int i = 0; i < n; ++i) {
    PlantLap lap{
        full.first_lap + i,
        full.laps[i].kind,
        {alloc[i].fuel_j, alloc[i].battery_delta_j, states[i].mass_kg, states[i].battery_j},
        full.laps[i].model.get()};
    const PlantResult r = plant(lap);
    used[i] = {r.fuel_j, r.battery_delta_j};
    times[i] = r.lap_time_s;
    states[i + 1] = {states[i].fuel_used_j + r.fuel_j, states[i].battery_j + r.battery_delta_j,
                     mass_after_fuel_kg(states[i].mass_kg, r.fuel_j, full.h_lhv_j_per_kg)};
  }
  RacePlan plan = race::plan_with_states(full, used, states);
  plan.race_time_s = 0.0;
  for (int i = 0; i < n; ++i) {  // the plant's times, not the map's
    plan.laps[i].lap_time_s = times[i];
    plan.race_time_s += times[i];
  }
  if (realised != nullptr) *realised = used;
  return plan;
}

}  // namespace

SimulationResult simulate_race(const RaceSetup& setup, const SimulationScenario& scenario,
                               const Plant& plant, const RaceOptions& options) {
  SimulationResult out;
  const RaceEvents everything = all_events(scenario);
  validate_events(setup, everything, "scenario.");
  const RaceProblem full = race_problem(setup, everything);
  const RaceProblem driven_problem = race_problem(
      setup, RaceEvents{scenario.pit_stops, scenario.safety_cars, {}, scenario.overtakes});
  const int n = setup.laps;
  const Plant& p = plant ? plant : Plant(map_plant);

  // The non-causal optimum.
  out.non_causal_solution = solve_race(full, options);
  if (out.non_causal_solution.ok()) {
    std::vector<Allocation> a(n);
    for (int i = 0; i < n; ++i)
      a[i] = {out.non_causal_solution.plan.laps[i].fuel_j,
              out.non_causal_solution.plan.laps[i].battery_delta_j};
    out.non_causal = drive(full, a, p, nullptr);
  }

  // The closed loop.
  std::vector<Allocation> applied(n);
  MpcMeasurement measured{1, 0.0, setup.initial_battery_j.value_or(setup.battery_window_j)};
  MpcUpdate previous;
  bool have_previous = false;
  double driven_s = 0.0;
  std::vector<std::string> warnings;
  for (int k = 1; k <= n; ++k) {
    measured.lap = k;
    MpcStep step;
    step.lap = k;
    MpcUpdate u = mpc_update(setup, known_at(scenario, k), measured, options,
                             have_previous ? &previous : nullptr);
    step.status = u.solution.status;
    step.iterations = u.solution.diagnostics.iterations;
    step.wall_time_s = u.solution.diagnostics.wall_time_s;
    if (u.solution.ok()) {
      step.mpc = u.allocation;
      step.planned_race_time_s = driven_s + u.solution.plan.race_time_s;
      previous = std::move(u);
      have_previous = true;
    } else if (have_previous && !previous.solution.plan.laps.empty() &&
               k - previous.solution.plan.laps.front().lap <
                   static_cast<int>(previous.solution.plan.laps.size())) {
      const PlanLap& old = previous.solution.plan.laps[k - previous.solution.plan.laps.front().lap];
      step.mpc = {old.fuel_j, old.battery_delta_j};
      warnings.push_back("lap " + std::to_string(k) + ": MPC update " +
                         race_status_name(u.solution.status) + " (" + u.solution.reason +
                         "); the previous plan's allocation is applied");
    } else {
      out.failure = "lap " + std::to_string(k) + ": MPC update " +
                    race_status_name(u.solution.status) + ": " + u.solution.reason;
      out.steps.push_back(step);
      return out;
    }
    step.applied = step.mpc;
    for (const ForcedAllocation& o : scenario.overrides)
      if (o.lap == k) {
        if (o.fuel_j) step.applied.fuel_j = *o.fuel_j;
        if (o.battery_delta_j) step.applied.battery_delta_j = *o.battery_delta_j;
        step.overridden = true;
      }
    applied[k - 1] = step.applied;
    if (step.overridden) {
      const double end = measured.battery_j + step.applied.battery_delta_j;
      if (end < 0.0 || end > setup.battery_window_j) {
        out.failure = "lap " + std::to_string(k) + ": the override takes the battery to " +
                      race::fmt_mj(end) + ", outside the window [0, " +
                      race::fmt_mj(setup.battery_window_j) + "]";
        out.steps.push_back(step);
        return out;
      }
    }
    // Drive lap k from the measured state (the plant's energies are the measurement).
    const RaceLap& lap = driven_problem.laps[k - 1];
    const double mass = mass_after_fuel_kg(setup.car_mass_kg + setup.fuel_load_kg,
                                           measured.fuel_used_j, setup.h_lhv_j_per_kg);
    const PlantResult r =
        p(PlantLap{k,
                   lap.kind,
                   {step.applied.fuel_j, step.applied.battery_delta_j, mass, measured.battery_j},
                   lap.model.get()});
    driven_s += r.lap_time_s;
    measured.fuel_used_j += r.fuel_j;
    measured.battery_j += r.battery_delta_j;
    // Round-off of a plan that ends exactly on a bound (the NLP's rows hold to 1e-9 MJ) is not
    // a state outside the window; anything beyond 1 J is, and mpc_update reports it.
    measured.battery_j = snap(measured.battery_j, 0.0, setup.battery_window_j);
    measured.fuel_used_j =
        snap(measured.fuel_used_j, 0.0, setup.fuel_load_kg * setup.h_lhv_j_per_kg);
    out.steps.push_back(step);
  }
  out.mpc = drive(driven_problem, applied, p, nullptr);
  out.mpc.warnings.insert(out.mpc.warnings.end(), warnings.begin(), warnings.end());
  for (int i = 0; i < n; ++i) out.mpc.laps[i].forced = out.steps[i].overridden;
  double total = 0.0;
  for (const MpcStep& s : out.steps) {
    out.max_update_s = std::max(out.max_update_s, s.wall_time_s);
    total += s.wall_time_s;
  }
  out.mean_update_s = total / n;
  out.completed = true;
  if (out.non_causal_solution.ok()) {
    out.comparison = compare_plans(out.mpc, out.non_causal);
    out.race_time_difference_s = out.mpc.race_time_s - out.non_causal.race_time_s;
  } else {
    out.failure =
        "non-causal Problem 1: " + std::string(race_status_name(out.non_causal_solution.status)) +
        ": " + out.non_causal_solution.reason;
  }
  return out;
}

}  // namespace pitwall::engine
