#pragma once
// The valid ranges of what a lap is solved from and how (engine/model/limits.hpp): the solver's
// options (LapOptions), a lap's inputs as a request states them (LapInputs) and the wall-clock
// budget of one solve (SolveBudget).
#include <optional>
#include <vector>

#include "engine/lap/lap_problem.hpp"
#include "engine/model/limits.hpp"

namespace pitwall::engine {

inline const std::vector<LimitRow<LapOptions>>& lap_options_limit_table() {
  static const std::vector<LimitRow<LapOptions>> table = {
      {{"tolerance", "1", 1e-12, 1e-2, true, true, false,
        "Ipopt's scaled KKT error: tighter than rounding never converges, looser is no optimum"},
       [](const LapOptions& o) { return o.tolerance; }},
      {{"max_iterations", "1", 1.0, 100000.0, true, true, false, "Ipopt's max_iter"},
       [](const LapOptions& o) { return static_cast<double>(o.max_iterations); }},
      {{"max_cpu_time_s", "s", 0.0, 86400.0, false, true, false,
        "every solve has a wall-clock limit, at most a day"},
       [](const LapOptions& o) { return o.max_cpu_time_s; }},
      {{"relaxation.brake_balance_tolerance_w", "W", 1e-6, 1e5, true, true, false,
        "PU power against the friction brakes tolerated before (55) is imposed"},
       [](const LapOptions& o) { return o.relaxation.brake_balance_tolerance_w; }},
      {{"relaxation.mgu_k_split_weight_s", "s", 0.0, 1e6, true, true, false,
        "an exact penalty keeps the MGU-K split complementary"},
       [](const LapOptions& o) { return o.relaxation.mgu_k_split_weight_s; }},
      {{"relaxation.control_regularization_s", "s", 0.0, std::numeric_limits<double>::infinity(),
        true, true, false, "a weight on the controls' squares, never a reward"},
       [](const LapOptions& o) { return o.relaxation.control_regularization_s; }},
      {{"relaxation.free_fuel_refinements", "1", 0.0, 10.0, true, true, false,
        "re-runs of the free-fuel lap's phase 2 with idle braking set to not braking"},
       [](const LapOptions& o) { return static_cast<double>(o.relaxation.free_fuel_refinements); }},
      {{"mumps_pivot_order", "1", 0.0, 7.0, true, true, false,
        "MUMPS orderings: 0 AMD .. 7 automatic"},
       [](const LapOptions& o) { return static_cast<double>(o.mumps_pivot_order); }},
  };
  return table;
}

// A lap's inputs as a request states them, each optional (absent: the nominal value): the
// allocation (36), (39), the mass and E_b,init (38). Also the inputs of a lap-time map's points
// and the conditions of a measured lap. Within these, the car and the rules bound them further
// (mass within the car's, energies within the battery window), checked where both are known.
struct LapInputs {
  std::optional<double> fuel_j;
  std::optional<double> battery_delta_j;
  std::optional<double> mass_kg;
  std::optional<double> battery_init_j;

  std::vector<FieldProblem> problems(const FieldNamer& namer = {}) const;
};

inline const std::vector<LimitRow<LapInputs>>& lap_inputs_limit_table() {
  static const std::vector<LimitRow<LapInputs>> table = {
      {{"fuel_j", "J", 0.0, 500e6, false, true, false,
        "a lap burns some fuel (36); a full-flow F1 lap burns about 100 MJ"},
       [](const LapInputs& l) { return *l.fuel_j; },
       [](const LapInputs& l) { return l.fuel_j.has_value(); }},
      {{"battery_delta_j", "J", -100e6, 100e6, true, true, false,
        "a lap's store energy change (39), far beyond any battery window"},
       [](const LapInputs& l) { return *l.battery_delta_j; },
       [](const LapInputs& l) { return l.battery_delta_j.has_value(); }},
      {{"mass_kg", "kg", 0.0, 5000.0, false, true, false, "car, driver and fuel"},
       [](const LapInputs& l) { return *l.mass_kg; },
       [](const LapInputs& l) { return l.mass_kg.has_value(); }},
      {{"battery_init_j", "J", 0.0, 100e6, true, true, false,
        "the store's energy at the lap's start (38), far beyond any battery window"},
       [](const LapInputs& l) { return *l.battery_init_j; },
       [](const LapInputs& l) { return l.battery_init_j.has_value(); }},
  };
  return table;
}

inline std::vector<FieldProblem> LapInputs::problems(const FieldNamer& namer) const {
  std::vector<FieldProblem> out;
  apply_limits(lap_inputs_limit_table(), *this, namer, "", out);
  return out;
}

// The wall-clock budget a request gives one solve (a lap, each solve of a car fit).
struct SolveBudget {
  double time_limit_s = 30.0;

  std::vector<FieldProblem> problems(const FieldNamer& namer = {}) const;
};

inline const std::vector<LimitRow<SolveBudget>>& solve_budget_limit_table() {
  static const std::vector<LimitRow<SolveBudget>> table = {
      {{"time_limit_s", "s", 0.0, 3600.0, false, true, false,
        "a solve takes seconds; an hour is a stuck one"},
       [](const SolveBudget& b) { return b.time_limit_s; }},
  };
  return table;
}

inline std::vector<FieldProblem> SolveBudget::problems(const FieldNamer& namer) const {
  std::vector<FieldProblem> out;
  apply_limits(solve_budget_limit_table(), *this, namer, "", out);
  return out;
}

}  // namespace pitwall::engine
