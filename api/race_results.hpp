#pragma once
// What the race use cases compute, before anything is presented: one typed result per use case
// (plan, sweep, MPC step, simulation), in the engine's units (energies in J). The use cases
// (api/race_use_cases.hpp's compute_*) return them; api/race_presenters.hpp turns each into the
// one Report whose document the tables view.
#include <optional>
#include <vector>

#include "api/post_evaluation.hpp"
#include "api/race_setup.hpp"
#include "engine/race/fuel_sweep.hpp"
#include "engine/race/mpc.hpp"
#include "engine/race/race_events.hpp"
#include "engine/race/race_plan.hpp"
#include "engine/race/race_simulator.hpp"
#include "engine/race/race_solution.hpp"

namespace pitwall::api {

// Plans re-solved lap by lap with the lap solver (api/post_evaluation.hpp); each plan's laps
// are tagged with its index in the list given.
struct PostEvalRun {
  PostEvalRequest request;
  PostEvaluation result;
};

// pitwall plan: Problem 1 against the heuristic (69), Fig. 12.
struct PlanResult {
  ResolvedRace race;
  engine::RaceEvents events;  // the pit stops, in race order
  std::vector<int> pit_laps;  // the in-laps as requested (the plot marks them)
  engine::RaceSolution optimal;
  engine::HeuristicRule heuristic_rule = engine::HeuristicRule::kEqualSplit;  // heuristic_rule_of
  engine::RacePlan heuristic;
  // Δ := heuristic - optimal; only when the optimal plan was found.
  std::optional<engine::PlanComparison> comparison;
  // Tags 0 (optimal) and 1 (heuristic); only when asked for and the optimal plan was found.
  std::optional<PostEvalRun> post;
};

// pitwall sweep: Problem 1 at each fuel load of a range, Fig. 13.
struct SweepResult {
  ResolvedRace race;  // resolved at the top of the range
  engine::FuelSweepOptions options;
  engine::FuelSweepResult sweep;
  std::optional<engine::FuelLoadSensitivity> sensitivity;  // none without an optimum
};

// pitwall mpc step: one shrinking-horizon update (Problem 3) at the start of lap k.
struct MpcStepResult {
  ResolvedRace race;
  int lap = 1;                // k
  double fuel_used_mj = 0.0;  // the measurement as given
  double battery_mj = 0.0;
  engine::RaceEvents events;  // known at lap k
  engine::MpcUpdate update;
};

// pitwall mpc simulate: the MPC through a scenario against the non-causal optimum, Fig. 14.
struct SimulateResult {
  ResolvedRace race;
  engine::SimulationScenario scenario;
  bool default_scenario = false;  // the paper's Fig. 14, not the request's
  engine::SimulationResult run;
  // Tags 0 (MPC) and 1 (non-causal); only when asked for and both races were driven.
  std::optional<PostEvalRun> post;

  // The MPC drove the whole race and the non-causal plan was found: there are two races to
  // compare.
  bool both_driven() const { return run.completed && run.non_causal_solution.ok(); }
};

}  // namespace pitwall::api
