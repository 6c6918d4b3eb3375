#pragma once
// Plans that are not Problem 1's solution: any per-lap allocation evaluated on the lap models
// (states by (3), (7), (12)), the heuristic of eq. (69), and the comparison quantities
// (66)-(68) between two plans.
#include <cstdint>
#include <vector>

#include "engine/race/race_problem.hpp"
#include "engine/race/race_solution.hpp"

namespace pitwall::engine {

struct Allocation {
  double fuel_j = 0.0;           // ΔE_f
  double battery_delta_j = 0.0;  // ΔE_b
};

// States from the problem's initial states and the allocations; lap times from each lap's
// model. Never refuses a plan: inputs outside a model's ranges are flagged (PlanLap::in_range)
// and every broken constraint of (4), (6), (9)-(11) is listed in plan.warnings. Throws
// InputError for an invalid problem or a number of allocations other than the lap count.
RacePlan evaluate_plan(const RaceProblem& problem, const std::vector<Allocation>& allocations);

// The rule-of-thumb plans an optimal plan is compared with. Both spread the fuel budget evenly
// over the laps, ΔE_f = (m_f H_lhv - E_f[first] - reserve) / N (69); they differ in the battery:
//  - kEqualSplit, eq. (69): the battery energy down to the final requirement spread evenly,
//    ΔE_b = (E_b,final - E_b[first]) / N (the paper's 4 MJ / N of discharge for a full start
//    and an empty end). Right for the 2014-21 rules, where a lap's use of the store is capped
//    per lap (4 MJ out, 2 MJ in) and the window rarely binds within a lap.
//  - kHoldMidWindow: the store brought to the middle of its window on the first lap, held there
//    (ΔE_b = 0) and emptied to the final requirement on the last. Under the 2026 rules a lap may
//    move the whole window (no per-lap deploy limit, 8.5 MJ recharge), and a store full at a
//    lap's start cannot harvest before it deploys: the equal split keeps it nearly full for the
//    first half of the race, which costs up to 0.3 s a lap (docs/strategy-2026.md).
// Forced allocations are kept and the rest is spread over (or held on) the other laps.
enum class HeuristicRule : std::uint8_t { kEqualSplit, kHoldMidWindow };
const char* heuristic_rule_name(HeuristicRule rule);  // "equal-split", "hold-mid-window"
std::vector<Allocation> heuristic_allocations(const RaceProblem& problem,
                                              HeuristicRule rule = HeuristicRule::kEqualSplit);
RacePlan heuristic_plan(const RaceProblem& problem,
                        HeuristicRule rule = HeuristicRule::kEqualSplit);

// Strategy y against strategy x, lap by lap (same number of laps).
struct PlanComparison {
  std::vector<double> mass_diff_kg;     // (66) Δm[i] = m_y[i] - m_x[i]
  std::vector<double> lap_time_diff_s;  // (67) ΔT_lap[i] = T_y[i] - T_x[i]
  // (68) ΔT_race[i] = sum_{j < i} (T_y[j] - T_x[j]), i = 1..N+1 (N+1 entries, the first 0).
  std::vector<double> race_time_diff_s;
  std::vector<double> fuel_diff_j;           // ΔE_f,y - ΔE_f,x
  std::vector<double> battery_delta_diff_j;  // ΔE_b,y - ΔE_b,x
  std::vector<double> battery_diff_j;        // E_b,y - E_b,x at the lap's start
  double total_s = 0.0;                      // T_race,y - T_race,x = race_time_diff_s.back()
};
// Throws InputError when the plans have different lap counts or lap numbers.
PlanComparison compare_plans(const RacePlan& x, const RacePlan& y);

namespace race {
struct PlanState {
  double fuel_used_j = 0.0;
  double battery_j = 0.0;
  double mass_kg = 0.0;
};
// A plan from allocations and the states at each lap's start and after the last (N+1 entries).
RacePlan plan_with_states(const RaceProblem& problem, const std::vector<Allocation>& allocations,
                          const std::vector<PlanState>& states);
}  // namespace race

}  // namespace pitwall::engine
