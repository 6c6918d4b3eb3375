#pragma once
// What the race use cases (api/race_*_use_case.cpp) share before and after their solves: pit
// stops from in-lap numbers, the lap kinds a race's events need, the fuel checks that make a
// fuel load or a measurement too small to finish bad input, and the post-evaluation of plans.
#include <map>
#include <set>
#include <string>
#include <vector>

#include "api/race_results.hpp"
#include "api/race_use_cases.hpp"
#include "engine/model/regulations.hpp"
#include "engine/race/race_events.hpp"
#include "engine/race/race_plan.hpp"
#include "engine/race/race_problem.hpp"

namespace pitwall::api {

// Pit stops from in-lap numbers, in race order: each in 1..N-1 (the out-lap must exist), no
// two sharing a lap. InputError naming `field` otherwise.
std::vector<engine::PitStop> pit_stops(const std::vector<int>& in_laps, int n,
                                       const std::string& field);

// The lap kinds the events need, and in `why` which event needs each (for the missing-map
// message of resolve_race).
std::set<engine::LapKind> kinds_of(const engine::RaceEvents& events,
                                   std::map<engine::LapKind, std::string>& why);

// A fuel load too small to finish is bad input naming `field`, with the least fuel load that
// finishes (engine::finishing_fuel_load_range). No fuel load at all finishing, or one too
// large, is left to the solve, which reports it as infeasible with the binding constraint.
void check_fuel_lasts(const engine::RaceProblem& problem, const std::string& field);

// The same for a measurement (an MPC step's problem): the fuel used so far leaves too little
// for laps k..N.
void check_fuel_remains(const engine::RaceProblem& problem, const std::string& field);

// The heuristic a plan is compared with under `rules` (engine::HeuristicRule): eq. (69)'s equal
// split where the rules cap a lap's use of the store (2014-21: 4 MJ out a lap), holding the
// store mid-window where only the window limits it (2026: no per-lap deploy limit).
engine::HeuristicRule heuristic_rule_of(const engine::Regulations& rules);

// Every lap of `plans` (tags 0, 1, ...) re-solved with the lap solver in worker processes.
PostEvalRun run_post_evaluation(const ResolvedRace& race, const PostEvalOptions& options,
                                const std::vector<const engine::RacePlan*>& plans);

}  // namespace pitwall::api
