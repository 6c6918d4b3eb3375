#pragma once
// The minimum-lap-time problem (Duhr et al. 2023, Problem 2, eqs. 14-55) as plain structs:
// what to solve (LapProblem) and how (LapOptions). The solver is engine/lap/lap_solver.hpp;
// the formulation is documented in docs/lap-solver.md.
#include <string>
#include <vector>

#include "engine/model/car.hpp"
#include "engine/model/error.hpp"
#include "engine/model/limits.hpp"
#include "engine/model/regulations.hpp"
#include "engine/model/smooth_nlp.hpp"
#include "engine/model/track.hpp"

namespace pitwall::engine {

// Pit-stop laps (paper, Appendix A): the pit-lane speed limit on [s_pit_entry, S] (in-lap,
// eq. 70) or on [0, s_pit_exit] (out-lap, eq. 71). The track must have a pit lane.
enum class PitVariant { kNone, kInLap, kOutLap };

// Variants are switches on one problem, not copies of it.
struct LapVariant {
  bool battery_path_bounds = false;  // eqs. (40)-(41): 0 <= E_b(s) <= window on the whole lap
  PitVariant pit = PitVariant::kNone;
};

// Limits that can be switched off, for validation runs (e.g. the NLP against the QSS lap,
// which has unlimited energy and no brake-balance coupling). Production solves keep all on,
// except fuel_energy for the free-fuel lap (docs/lap-solver.md, "The free-fuel lap"): without
// (36) only the fuel-flow limit (27) bounds the fuel, LapProblem::fuel_j is ignored, and the
// lap burns what makes it fastest (the kink of Fig. 8).
struct LapModelSwitches {
  bool fuel_energy = true;           // (36): E_f(S) = Delta E_f
  bool battery_energy = true;        // (39): E_b(S) = E_b,init + Delta E_b
  bool per_lap_mgu_k_limits = true;  // store -> MGU-K and MGU-K -> store DC energy per lap
  bool brake_balance = true;         // (51)-(55); off: friction brakes free, no coupling
};

// The most laps one NLP holds (a run of laps, LapProblem::laps): a race's.
inline constexpr int kLapsPerRunMax = 100;

struct LapProblem {
  Track track;  // sampled at the step of the discretisation (docs/lap-solver.md)
  Car car;
  Regulations rules;
  // Delta E_f, chemical fuel energy of the lap (36); unused when model.fuel_energy is off.
  double fuel_j = 0.0;
  double battery_delta_j = 0.0;  // Delta E_b (39), > 0 charges the store
  double mass_kg = 0.0;          // car mass for the lap (constant over it, as in the paper)
  double battery_init_j = 0.0;   // E_b,init (38); matters only with battery_path_bounds
  // A lap with Overtake (2026 B7.2): the deploy limit is the rules' Overtake curve
  // (C5.2.8(ii)) instead of the normal taper, and the MGU-K -> store limit rises by the rules'
  // Overtake bonus (C5.2.10). The rules must have an Overtake curve.
  bool overtake = false;
  LapVariant variant;
  LapModelSwitches model;

  // Several laps as one NLP (the full-race problem, engine/race_direct/): `track` is then the
  // run, the lap driven `laps` times in a row on one grid (engine/track/repeat_laps.hpp), so the
  // speed is continuous from lap to lap, and periodic over the whole run as a single lap is over
  // itself. fuel_j and battery_delta_j are the run's (36), (39); the per-lap MGU-K energy limits
  // hold lap by lap. 1: the lap.
  int laps = 1;
  // A run's pit stops: each lap's pit variant (in-lap: the pit-lane limit from the pit entry to
  // the lap's end, eq. 70; out-lap: from its start to the pit exit, eq. 71), in the lap's own
  // coordinates; empty: none. A single lap takes variant.pit.
  std::vector<PitVariant> lap_pit;
  // Per interval of the track: the car's mass there (a run burns its fuel as it goes); empty:
  // mass_kg everywhere.
  std::vector<double> interval_mass_kg;
  // Per interval: a price on its fuel energy, s per J, added to the objective: how the fuel
  // burned there makes every later interval heavier, to first order (race_direct.cpp); empty:
  // none, the objective is the lap time.
  std::vector<double> fuel_price_s_per_j;

  // fuel_j and battery_delta_j as budgets rather than allocations (a race's: the fuel the car
  // may burn, the battery energy it must keep): (36) E_f(S) <= fuel_j and (39)
  // E_b(S) >= E_b,init + battery_delta_j. false: both are equalities, as a lap's allocation.
  bool budgets_as_bounds = false;

  // The mass on interval i.
  double mass_of_interval_kg(int i) const {
    return interval_mass_kg.empty() ? mass_kg : interval_mass_kg[static_cast<std::size_t>(i)];
  }
};

// Brake balance and MGU-K split (docs/lap-solver.md, "Brake balance", "MGU-K split").
// (54)-(55) bind only where fuel is burned against the brakes (the rising branch of Fig. 8).
// The solver first solves without the (55) coupling; if the result puts more than
// brake_balance_tolerance_w of PU power against the friction brakes beyond (55), it fixes each
// interval's regime from the sign of r = P_p + c_s P_e0 (braking where the car decelerates
// faster than engine-drag coasting, which (22)-(23), (51)-(55) require) and solves again with
// (55) as a linear row on the braking intervals and no friction braking elsewhere: exact, no
// relaxation. The MGU-K split P_k = P_k+ + P_k- is kept complementary by the exact penalty
// mgu_k_split_weight_s * sum_i P_k+ (-P_k-) (forces in 10 kN).
//
// Runs with fixed brake regimes (phase 2, and warm starts that inherit regimes; right of the kink
// of Fig. 8) are conditioned for the rising branch (docs/lap-solver.md, "Rising branch"): with
// fixed_regime_convex_hessian, the lap energy rows (31), (37)/(39), whose multipliers grow large
// there and whose loss terms are indefinite in (speed, control), enter Ipopt's Hessian by their
// positive semidefinite part until the barrier parameter reaches `tolerance`, exactly after that
// (same problem, same KKT conditions: only Ipopt's Newton model changes).
//
// free_fuel_refinements: the free-fuel lap's phase 2 (no (36)) is re-run at most this often with
// its idle braking intervals set to not braking, while that is faster (docs/lap-solver.md, "The
// free-fuel lap"). 0: phase 2 as classified.
struct LapRelaxation {
  double brake_balance_tolerance_w = 10.0;
  double mgu_k_split_weight_s = 1e-2;
  double control_regularization_s = 0.0;  // s per (10 kN)^2 per interval
  bool fixed_regime_convex_hessian = true;
  int free_fuel_refinements = 3;
};

struct LapOptions {
  double tolerance = 1e-6;       // Ipopt tol (scaled KKT error)
  int max_iterations = 500;      // Ipopt max_iter
  double max_cpu_time_s = 30.0;  // wall-clock limit of one solve; always set
  LapRelaxation relaxation;
  int print_level = 0;  // Ipopt print_level (0 = silent, 5 = per iteration)
  bool print_timing_statistics = false;
  bool derivative_check = false;  // Ipopt derivative_test = second-order (slow; small tracks)
  // Linear-solver ordering for MUMPS (Ipopt mumps_pivot_order): 0 AMD, 2 AMF, 4 PORD, 6 QAMD,
  // 7 automatic.
  int mumps_pivot_order = 7;
  // Keep MUMPS's ordering and analysis across solves with one sparsity pattern
  // (engine/model/cached_mumps.hpp); same factorisations, without re-ordering at every solve.
  bool reuse_mumps_analysis = true;
  // With the above: eliminate the KKT system's slack rows before MUMPS factorises it
  // (engine/model/slack_elimination.hpp): the same system, half the factorisation's work.
  bool eliminate_slack_rows = true;
  // With the above: factorise with the frontal LDLᵀ (engine/model/frontal_ldlt.hpp) instead of
  // MUMPS; the KKT system is banded, and MUMPS's cost here is its per-front overhead.
  bool frontal_factorisation = true;
  // Expert: extra Ipopt options in ipopt.opt syntax ("name value" per line), applied last.
  std::string ipopt_options;
  // Called after each Ipopt iteration of every run of the solve (progress of long solves, such
  // as a whole race's); wall_time_s counts from that run's start. Empty: none.
  NlpIterationCallback iteration_callback;

  // lap_options_limit_table() (engine/lap/lap_limits.hpp) and the values with gaps in their
  // range, named by `namer`; empty when valid.
  std::vector<FieldProblem> problems(const FieldNamer& namer = {}) const;
  bool IsValid() const { return problems().empty(); }
  void validate() const;  // throws InputError naming each bad field
};

// Checks the problem (track sampling, car and rule values the NLP needs, mass, allocations,
// variant against the track). Throws InputError naming the fields.
void validate_lap_problem(const LapProblem& problem);
std::vector<FieldProblem> lap_problem_problems(const LapProblem& problem);

}  // namespace pitwall::engine
