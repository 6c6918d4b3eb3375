#include "api/race_common.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/model/error.hpp"
#include "engine/race/race_feasibility.hpp"

namespace pitwall::api {
namespace {

using engine::InputError;
using engine::LapKind;

constexpr double kMj = 1e-6;

// Round a kilogram figure up to the 0.01 kg the messages print, so ">= 88.01 kg" suffices.
double ceil_centi(double kg) {
  return std::ceil(kg * 100.0 - 1e-6) / 100.0;
}

}  // namespace

// An in-lap right after another stop's in-lap would be that stop's out-lap.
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
  for (const auto& o : e.overtakes) {
    kinds.insert(LapKind::kOvertake);
    if (!why.count(LapKind::kOvertake))
      why[LapKind::kOvertake] = "the Overtake from lap " + std::to_string(o.first_lap);
  }
  return kinds;
}

// Exact: the maps' smallest allocations, the reserve and every lap's map mass range.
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

engine::HeuristicRule heuristic_rule_of(const engine::Regulations& rules) {
  return std::isinf(rules.es_to_k_max_per_lap_j) ? engine::HeuristicRule::kHoldMidWindow
                                                 : engine::HeuristicRule::kEqualSplit;
}

engine::HeuristicRule parse_heuristic_rule(const std::string& text, const std::string& field) {
  for (const auto rule :
       {engine::HeuristicRule::kEqualSplit, engine::HeuristicRule::kHoldMidWindow})
    if (text == engine::heuristic_rule_name(rule)) return rule;
  throw engine::InputError(field, "is '" + text + "'", "equal-split | hold-mid-window");
}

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

PostEvalRun run_post_evaluation(const ResolvedRace& race, const PostEvalOptions& options,
                                const std::vector<const engine::RacePlan*>& plans) {
  if (options.worker_command.empty())
    throw std::invalid_argument("post-evaluation needs the worker command");
  PostEvalRun run;
  run.request.worker_command = options.worker_command;
  run.request.workers = options.workers;
  run.request.progress = options.progress;
  for (std::size_t i = 0; i < plans.size(); ++i) add_plan_laps(run.request, *plans[i], i);
  for (const auto& l : run.request.laps) {
    if (!run.request.setups.count(l.kind)) run.request.setups[l.kind] = lap_setup_for(race, l.kind);
  }
  run.result = post_evaluate(run.request);
  return run;
}

}  // namespace pitwall::api
