#pragma once
// A race plan (per-lap allocations, states and lap times), the race solver's result, its
// diagnostics and its warm start.
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "engine/race/race_families.hpp"
#include "engine/race/race_problem.hpp"

namespace pitwall::engine {

struct PlanLap {
  int lap = 0;  // 1-based race lap number
  LapKind kind = LapKind::kNormal;
  double fuel_j = 0.0;                // ΔE_f[i], fuel energy allocated to the lap
  double battery_delta_j = 0.0;       // ΔE_b[i] (< 0: discharge)
  double fuel_used_j = 0.0;           // E_f[i] at the lap's start (3)
  double battery_j = 0.0;             // E_b[i] at the lap's start (7)
  double mass_kg = 0.0;               // m[i] at the lap's start (12)
  double fuel_mass_kg = 0.0;          // ΔE_f[i] / H_lhv, fuel burnt in the lap
  double lap_time_s = 0.0;            // M_i at the lap's inputs (2)
  double nominal_s = 0.0;             // T_nom (58)
  double battery_correction_s = 0.0;  // ΔT_b (62)
  bool forced = false;                // a forced allocation fixed ΔE_f or ΔE_b
  bool in_range = true;               // all four map inputs inside the lap model's ranges
};

struct RacePlan {
  std::vector<PlanLap> laps;
  double race_time_s = 0.0;        // sum of the laps' times (1)
  double fuel_energy_j = 0.0;      // sum of ΔE_f over the laps
  double final_fuel_used_j = 0.0;  // E_f[N+1]
  double final_battery_j = 0.0;    // E_b[N+1]
  double final_mass_kg = 0.0;      // m[N+1]
  double fuel_left_kg = 0.0;       // m_f - E_f[N+1] / H_lhv
  std::vector<std::string> warnings;
};

enum class RaceStatus {
  kOptimal,
  kAcceptable,  // Ipopt's acceptable level, not the requested tolerance
  kInfeasible,  // no plan satisfies the constraints: binding_constraint says which
  kIterationLimit,
  kTimeLimit,
  kNumericalFailure,
  kBusy,  // another race solve runs in this process (Ipopt is not thread-safe)
};
const char* race_status_name(RaceStatus status);

// Primal and dual values of the NLP in its internal units (energies in MJ, masses in kg, times
// in s), per lap so that the MPC can shift them by a lap.
struct RaceWarmStart {
  static constexpr int kLapVariables = 7;  // ΔE_f, ΔE_b, T_nom, ΔT_b, E_f, E_b, m
  static constexpr int kEndVariables = 3;  // E_f, E_b, m after the last lap
  struct Lap {
    std::array<double, kLapVariables> x{}, z_l{}, z_u{};
    // The lap's row multipliers family by family (race_families.hpp): the balances (3), (7),
    // (12), then the epigraph rows (63)-(64); family_rows: how many rows each family had.
    std::vector<double> lambda;
    std::array<int, race::kFamilyCount> family_rows{};
  };
  std::vector<Lap> laps;
  std::array<double, kEndVariables> x_end{}, z_l_end{}, z_u_end{};

  bool empty() const { return laps.empty(); }
  // Drops the first `laps_done` laps: the start for Problem 3 one or more laps later.
  RaceWarmStart shifted(int laps_done) const;
};

struct RaceDiagnostics {
  int iterations = 0;
  double wall_time_s = 0.0;
  double ipopt_time_s = 0.0;
  int ipopt_return_code = 0;
  int variables = 0;
  int constraints = 0;
  bool warm_started = false;
  double objective_s = 0.0;
  // Ipopt's unscaled KKT measures at the returned point (internal units, see RaceWarmStart).
  double dual_infeasibility = 0.0;
  double constraint_violation = 0.0;
  double complementarity = 0.0;
  double epigraph_gap_s = 0.0;       // max over laps of T_nom + ΔT_b - M_i (65), >= 0
  int derivative_check_errors = -1;  // -1: not run
  std::string derivative_check_output;
};

struct RaceSolution {
  RaceStatus status = RaceStatus::kNumericalFailure;
  std::string reason;              // empty when optimal
  std::string binding_constraint;  // when infeasible: the constraint that cannot be met
  int binding_lap = 0;             // its lap number (0: the race as a whole)
  // When the fuel cannot last: the least fuel load (kg) with which these maps can finish.
  double minimum_fuel_load_kg = std::numeric_limits<double>::quiet_NaN();
  RacePlan plan;  // filled for every status Ipopt produced a point for
  RaceWarmStart warm;
  RaceDiagnostics diagnostics;

  bool ok() const { return status == RaceStatus::kOptimal || status == RaceStatus::kAcceptable; }
};

// How Ipopt solves the race NLP's KKT systems. A plan is a chain of laps, each coupled to the
// next only through its end states, so the KKT matrix is banded: kFrontal eliminates its slack
// rows and factorises the rest in one front sliding along the band (the lap solver's
// engine/model/cached_mumps.hpp and frontal_ldlt.hpp, analysis kept per pattern); kMumps is
// Ipopt's own MUMPS interface, whose per-front overhead dominates on a system this small.
enum class RaceLinearSolver { kFrontal, kMumps };

struct RaceOptions {
  double tolerance = 1e-8;  // Ipopt tol on the internal units
  int max_iterations = 300;
  double max_cpu_time_s = 30.0;
  int print_level = 0;
  bool derivative_check = false;  // Ipopt's second-order derivative test (slow; tests only)
  std::string ipopt_options;      // extra Ipopt options, "name value" per line (tuning)
  RaceLinearSolver linear_solver = RaceLinearSolver::kFrontal;
};

}  // namespace pitwall::engine
