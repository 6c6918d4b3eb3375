#pragma once
// The full-race problem (the paper's benchmark of §VI-B, on Pitwall's full model): every lap of
// the race in one minimum-time NLP, so that the lap-time-map decomposition of Problem 1 can be
// measured against it on the user's car and track (docs/race-direct.md).
//
// The NLP is the lap NLP (engine/lap, docs/lap-solver.md) over the run of `laps` laps on one
// grid (LapProblem::laps): speed continuous from lap to lap, the fuel energy of the whole race
// as one row (36), the battery a state with its path bounds (40)-(41) everywhere, ending at the
// required energy (9), and the per-lap MGU-K energy limits lap by lap. The mass falls with the
// fuel burned, dm/ds = -P_f / (H_lhv v): the NLP takes a mass per interval, and an outer
// iteration makes it the car plus the fuel left there, with the fuel of each interval priced by
// what its mass costs every later interval (the first-order coupling), so that at the fixed point
// the KKT conditions are those of the problem with the mass as a state.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/lap/lap_problem.hpp"
#include "engine/lap/lap_solution.hpp"

namespace pitwall::engine {

struct DirectRaceProblem {
  Track track;  // one lap, sampled at the discretisation's step
  Car car;
  Regulations rules;
  int laps = 0;                             // N
  double fuel_load_kg = 0.0;                // m_f at the start (6), (13)
  double car_mass_kg = 0.0;                 // m_car, without fuel (13)
  double final_fuel_min_kg = 0.0;           // fuel left at the flag: the race burns the rest (6)
  std::optional<double> initial_battery_j;  // E_b at the start; default: the full window (8)
  double final_battery_min_j = 0.0;         // E_b at the flag (9)
  // Pit stops: a stop at the end of each of these laps (1-based, ascending): the lap is an
  // in-lap, the next an out-lap (paper, Appendix A, eqs. 70-71). The track needs a pit lane.
  std::vector<int> pit_in_laps;

  double initial_battery_or_full_j() const {
    return initial_battery_j.value_or(rules.battery_window_j);
  }
};

struct DirectRaceOptions {
  LapOptions lap;               // the NLP's; max_cpu_time_s bounds each of its solves
  int max_mass_iterations = 8;  // outer iterations on the mass profile
  // Converged when the profile moves less than this on every interval, and the fuel prices
  // change the objective, on the solution's fuel, by less than price_tolerance_s.
  double mass_tolerance_kg = 1e-3;
  double price_tolerance_s = 1e-4;
  // Price each interval's fuel by the mass it carries to the later ones (off: the mass profile
  // follows the fuel, but the NLP does not see that burning fuel lightens the car).
  bool mass_coupling = true;
  // How the mass follows the fuel: continuously (the car on each interval is the car and the
  // fuel left there), or held at each lap's start mass through the lap, as Problem 1's lap-time
  // maps take it (m[i] of (12)): the difference between the two is what that approximation
  // costs (docs/race-direct.md).
  enum class MassModel { kContinuous, kLapStart };
  MassModel mass_model = MassModel::kContinuous;
};

struct DirectRaceLap {
  int lap = 0;                         // 1-based
  PitVariant pit = PitVariant::kNone;  // an in-lap, an out-lap, or neither
  double lap_time_s = 0.0;
  double fuel_j = 0.0;  // ΔE_f of the lap
  double battery_delta_j = 0.0;
  double battery_init_j = 0.0;  // E_b at the lap's start
  double mass_kg = 0.0;         // at the lap's start: the car and the fuel left
  double es_to_k_j = 0.0;       // store -> MGU-K DC energy (the per-lap deploy limit's)
  double k_to_es_j = 0.0;       // MGU-K -> store DC energy (the per-lap harvest limit's)
};

// After each Ipopt iteration of the run's NLP, and after each outer iteration (the NLP solved on
// one mass profile).
struct DirectRaceProgress {
  int iteration = 0;            // the outer iteration, 1-based (running, or just ended)
  bool iteration_done = false;  // false: an Ipopt iteration within it; true: its end
  // Of the Ipopt iterate (iteration_done == false): its count within the outer iteration, the
  // objective (the run's time plus the fuel's price, s), its scaled infeasibilities and the
  // barrier parameter, which falls towards the tolerance as the solve nears its end.
  int nlp_iteration = 0;
  double objective_s = 0.0;
  double inf_pr = 0.0;
  double inf_du = 0.0;
  double mu = 0.0;
  // At an outer iteration's end (iteration_done == true).
  double race_time_s = 0.0;
  double mass_change_kg = 0.0;  // max over intervals of the profile's change
  int nlp_iterations = 0;       // Ipopt iterations so far, over all outer iterations
  double wall_time_s = 0.0;     // since the start
};

struct DirectRaceSolution {
  LapStatus status = LapStatus::kNumericalFailure;
  std::string reason;
  std::vector<FieldProblem> input_problems;  // for kInvalidInput
  double race_time_s = 0.0;                  // sum of the laps' times (1)
  std::vector<DirectRaceLap> laps;
  int mass_iterations = 0;
  // max over intervals of |m_i - (m_car + fuel left where its mass is taken: its midpoint, or
  // its lap's start)| of the last solve's profile against its own fuel: 0 at the fixed point.
  double mass_residual_kg = 0.0;
  int nlp_iterations = 0;  // Ipopt iterations over all outer iterations
  double wall_time_s = 0.0;
  int nodes = 0;
  int variables = 0;
  int constraints = 0;
  LapSolution run;  // the last solve over the whole run (trajectory, energies, diagnostics)
  std::vector<std::string> warnings;

  bool converged() const {
    return status == LapStatus::kOptimal || status == LapStatus::kAcceptable;
  }
};

// Throws nothing: bad input is kInvalidInput with input_problems naming the fields
// ("laps", "fuel_load_kg", ...) and their limits.
DirectRaceSolution solve_race_direct(
    const DirectRaceProblem& problem, const DirectRaceOptions& options = {},
    const std::function<void(const DirectRaceProgress&)>& progress = {});

}  // namespace pitwall::engine
