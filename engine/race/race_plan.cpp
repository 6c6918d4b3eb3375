#include "engine/race/race_plan.hpp"

#include <cmath>
#include <string>

#include "engine/model/error.hpp"
#include "engine/race/race_bounds.hpp"

namespace pitwall::engine {

using race::fmt_kg;
using race::fmt_mj;

namespace race {

RacePlan plan_with_states(const RaceProblem& p, const std::vector<Allocation>& alloc,
                          const std::vector<PlanState>& states) {
  RacePlan plan;
  const int n = p.lap_count();
  plan.laps.resize(n);
  LapPieces pc;
  for (int i = 0; i < n; ++i) {
    const RaceLap& lap = p.laps[i];
    PlanLap& out = plan.laps[i];
    out.lap = p.first_lap + i;
    out.kind = lap.kind;
    out.fuel_j = alloc[i].fuel_j;
    out.battery_delta_j = alloc[i].battery_delta_j;
    out.fuel_used_j = states[i].fuel_used_j;
    out.battery_j = states[i].battery_j;
    out.mass_kg = states[i].mass_kg;
    out.fuel_mass_kg = out.fuel_j / p.h_lhv_j_per_kg;
    const MapInput in{out.fuel_j, out.battery_delta_j, out.mass_kg, out.battery_j};
    lap.model->evaluate(in, pc);
    out.nominal_s = pc.nominal_s();
    out.battery_correction_s = pc.correction_s();
    out.lap_time_s = out.nominal_s + out.battery_correction_s;
    out.forced = lap.fixed_fuel_j.has_value() || lap.fixed_battery_delta_j.has_value();
    const std::vector<std::string> bad = out_of_range_inputs(lap.model->ranges(), in);
    out.in_range = bad.empty();
    if (!bad.empty()) {
      std::string names;
      for (const auto& b : bad) names += (names.empty() ? "" : ", ") + b;
      plan.warnings.push_back("lap " + std::to_string(out.lap) + ": " + names +
                              " outside the map's data range (the map extrapolates)");
    }
    plan.race_time_s += out.lap_time_s;
    plan.fuel_energy_j += out.fuel_j;
  }
  plan.final_fuel_used_j = states.back().fuel_used_j;
  plan.final_battery_j = states.back().battery_j;
  plan.final_mass_kg = states.back().mass_kg;
  plan.fuel_left_kg = p.fuel_load_kg - plan.final_fuel_used_j / p.h_lhv_j_per_kg;
  return plan;
}

}  // namespace race

RacePlan evaluate_plan(const RaceProblem& p, const std::vector<Allocation>& alloc) {
  validate_race_problem(p);
  if (static_cast<int>(alloc.size()) != p.lap_count())
    throw InputError("allocations",
                     "got " + std::to_string(alloc.size()) + " allocations for " +
                         std::to_string(p.lap_count()) + " laps",
                     "one per lap");
  const int n = p.lap_count();
  std::vector<race::PlanState> states(n + 1);
  states[0] = {p.initial_fuel_used_j, p.initial_battery_or_full_j(), p.initial_mass_kg()};
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(alloc[i].fuel_j) || !std::isfinite(alloc[i].battery_delta_j))
      throw InputError("allocations[" + std::to_string(i) + "]", "not finite");
    states[i + 1] = {states[i].fuel_used_j + alloc[i].fuel_j,         // (3)
                     states[i].battery_j + alloc[i].battery_delta_j,  // (7)
                     mass_after_fuel_kg(states[i].mass_kg, alloc[i].fuel_j, p.h_lhv_j_per_kg)};
  }
  RacePlan plan = race::plan_with_states(p, alloc, states);
  // Constraints the plan breaks (a tolerance of 1 J / 1 mJ for round-off).
  const double cap = (p.fuel_load_kg - p.final_fuel_min_kg) * p.h_lhv_j_per_kg;
  if (plan.final_fuel_used_j > cap + 1.0)
    plan.warnings.push_back("(6) uses " + fmt_mj(plan.final_fuel_used_j) +
                            " of fuel energy, more than the " + fmt_mj(cap) + " available");
  for (int i = 0; i < n; ++i) {
    if (alloc[i].fuel_j < 0.0)
      plan.warnings.push_back("(4) lap " + std::to_string(p.first_lap + i) +
                              ": negative fuel allocation");
  }
  for (int i = 0; i <= n; ++i) {
    const double e = states[i].battery_j;
    if (e < -1.0 || e > p.battery_window_j + 1.0)
      plan.warnings.push_back("(10)-(11) battery energy " + fmt_mj(e) + " at the start of lap " +
                              std::to_string(p.first_lap + i) + " outside the window");
  }
  if (plan.final_battery_j < p.final_battery_min_j - 1.0)
    plan.warnings.push_back("(9) final battery energy " + fmt_mj(plan.final_battery_j) +
                            " below the required " + fmt_mj(p.final_battery_min_j));
  return plan;
}

const char* heuristic_rule_name(HeuristicRule rule) {
  return rule == HeuristicRule::kHoldMidWindow ? "hold-mid-window" : "equal-split";
}

std::vector<Allocation> heuristic_allocations(const RaceProblem& p, HeuristicRule rule) {
  validate_race_problem(p);
  const int n = p.lap_count();
  int free_fuel = 0, free_battery = 0, last_free_battery = -1;
  double fuel = p.fuel_budget_j();
  const double final_j = std::max(0.0, p.final_battery_min_j);
  double battery = final_j - p.initial_battery_or_full_j();
  for (int i = 0; i < n; ++i) {
    const RaceLap& lap = p.laps[i];
    if (lap.fixed_fuel_j)
      fuel -= *lap.fixed_fuel_j;
    else
      ++free_fuel;
    if (lap.fixed_battery_delta_j) {
      battery -= *lap.fixed_battery_delta_j;
    } else {
      ++free_battery;
      last_free_battery = i;
    }
  }
  std::vector<Allocation> out(n);
  double stored_j = p.initial_battery_or_full_j();  // E_b at the lap's start (7)
  for (int i = 0; i < n; ++i) {
    const RaceLap& lap = p.laps[i];
    out[i].fuel_j = lap.fixed_fuel_j ? *lap.fixed_fuel_j : fuel / free_fuel;  // (69)
    if (lap.fixed_battery_delta_j) {
      out[i].battery_delta_j = *lap.fixed_battery_delta_j;
    } else if (rule == HeuristicRule::kEqualSplit) {
      out[i].battery_delta_j = battery / free_battery;  // (69)
    } else {
      // Hold mid-window: the store's energy at the end of this lap is the middle of the window,
      // or the final requirement after the last free lap. Laps with a forced ΔE_b between them
      // move the store and the next free lap brings it back.
      const double target = i == last_free_battery ? final_j : 0.5 * p.battery_window_j;
      out[i].battery_delta_j = target - stored_j;
    }
    stored_j += out[i].battery_delta_j;
  }
  return out;
}

RacePlan heuristic_plan(const RaceProblem& p, HeuristicRule rule) {
  return evaluate_plan(p, heuristic_allocations(p, rule));
}

PlanComparison compare_plans(const RacePlan& x, const RacePlan& y) {
  if (x.laps.size() != y.laps.size())
    throw InputError("plans",
                     "plans have " + std::to_string(x.laps.size()) + " and " +
                         std::to_string(y.laps.size()) + " laps",
                     "the same number of laps");
  PlanComparison c;
  const std::size_t n = x.laps.size();
  c.race_time_diff_s.push_back(0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const PlanLap& a = x.laps[i];
    const PlanLap& b = y.laps[i];
    if (a.lap != b.lap)
      throw InputError("plans.laps[" + std::to_string(i) + "].lap",
                       "lap " + std::to_string(a.lap) + " against lap " + std::to_string(b.lap),
                       "the same lap numbers");
    c.mass_diff_kg.push_back(b.mass_kg - a.mass_kg);
    c.lap_time_diff_s.push_back(b.lap_time_s - a.lap_time_s);
    c.race_time_diff_s.push_back(c.race_time_diff_s.back() + c.lap_time_diff_s.back());
    c.fuel_diff_j.push_back(b.fuel_j - a.fuel_j);
    c.battery_delta_diff_j.push_back(b.battery_delta_j - a.battery_delta_j);
    c.battery_diff_j.push_back(b.battery_j - a.battery_j);
  }
  c.total_s = c.race_time_diff_s.back();
  return c;
}

}  // namespace pitwall::engine
