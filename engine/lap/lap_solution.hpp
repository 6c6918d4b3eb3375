#pragma once
// What a lap solve returns: a named status with a reason a person can act on, the lap time,
// per-node trajectories, energy totals, sensitivities, solver diagnostics and the warm start
// for the next solve.
#include <limits>
#include <string>
#include <vector>

#include "engine/model/error.hpp"

namespace pitwall::engine {

enum class LapStatus {
  kOptimal,           // converged to the requested tolerance
  kAcceptable,        // converged to Ipopt's acceptable tolerance only
  kInfeasible,        // the allocation or the variant cannot be met; `reason` names the limit
  kIterationLimit,    // max_iterations reached
  kTimeLimit,         // max_cpu_time_s reached
  kNumericalFailure,  // Ipopt gave up (restoration failure, bad values, ...)
  kInvalidInput,      // the problem or the options failed validation; see input_problems
  kBusy,              // another solve is running in this process (Ipopt/MUMPS are not
                      // thread-safe: one solve per process at a time)
};

const char* to_string(LapStatus status);

// States at the nodes s_i = i * step (i = 0..n-1, the lap closes at s = S with v(S) = v(0));
// controls are held over the interval [s_i, s_{i+1}) and are reported at its start node.
struct LapTrajectory {
  std::vector<double> s_m;
  std::vector<double> t_s;    // time at s_i, t_0 = 0
  std::vector<double> v_mps;  // v(s_i)
  std::vector<double> p_f_w;  // fuel power (25)
  std::vector<double> p_e_w;  // engine power (28)
  std::vector<double> p_k_w;  // MGU-K mechanical power, + deploy, - harvest
  std::vector<double> p_h_w;  // MGU-H power (29), <= 0
  std::vector<double> p_b_w;  // battery terminal power (30), > 0 discharging
  std::vector<double> e_f_j;  // fuel energy used up to s_i (34)-(35)
  std::vector<double> e_b_j;  // battery energy at s_i (37)-(38)
  std::vector<double> p_brake_front_w;
  std::vector<double> p_brake_rear_w;
  std::vector<double> r_wg;  // waste-gate position, 0 closed .. 1 open (0 where P_f = 0)
  // Brake-balance slack eps of (52)-(53), W.
  std::vector<double> brake_balance_slack_w;
  // Grip usage of the traction (46) and braking (47) half-ellipses at node i, with the mean of
  // the two adjacent intervals' forces at the node's speed (the half-ellipse of the other sign
  // shows the lateral part only); <= 1 when feasible.
  std::vector<double> grip_traction;
  std::vector<double> grip_braking;
};

struct LapEnergy {
  double fuel_j = 0.0;           // sum P_f dt (36)
  double es_to_k_j = 0.0;        // DC energy store -> MGU-K (deploy), sum of P_k,dc > 0
  double k_to_es_j = 0.0;        // DC energy MGU-K -> store (harvest), sum of -P_k,dc < 0
  double mgu_h_j = 0.0;          // DC energy MGU-H -> store, sum of -P_h,dc
  double aux_j = 0.0;            // auxiliaries, P_aux T
  double battery_delta_j = 0.0;  // E_b(S) - E_b(0) = -sum P_i dt (37)
};

// Derivatives of the optimal lap time, from the multipliers of (36) and (39) and from the
// Lagrangian's derivative with respect to m (the multiplier m would have as a variable fixed
// by an equality). Valid when the status is optimal or acceptable.
// Without (36) (LapModelSwitches::fuel_energy off, the free-fuel lap) the lap burns what the
// fuel-flow limit (27) lets it, there is no allocation to differentiate by: fuel_priced is
// false and dt_dfuel_s_per_j is 0 (the lap time is stationary in the fuel it burns); the
// battery and mass derivatives keep their meaning.
struct LapSensitivities {
  bool valid = false;
  bool fuel_priced = true;           // false without (36): dt_dfuel_s_per_j does not apply
  double dt_dfuel_s_per_j = 0.0;     // dT / d Delta E_f
  double dt_dbattery_s_per_j = 0.0;  // dT / d Delta E_b
  double dt_dmass_s_per_kg = 0.0;    // dT / dm
  // With LapProblem::interval_mass_kg: dT / dm_i for the mass on each interval (they sum to
  // dt_dmass_s_per_kg); empty otherwise.
  std::vector<double> dt_dinterval_mass_s_per_kg;
};

struct LapDiagnostics {
  int iterations = 0;              // all phases
  int brake_phases = 1;            // 2 when the brake regimes had to be fixed (rising branch)
  double wall_time_s = 0.0;        // whole solve: setup, initial guess, Ipopt, post-processing
  double ipopt_time_s = 0.0;       // inside IpoptApplication::OptimizeTNLP
  double cpu_time_s = 0.0;         // process CPU time of the whole solve
  double evaluation_time_s = 0.0;  // inside our function/derivative callbacks
  int ipopt_return_code = 0;       // Ipopt::ApplicationReturnStatus
  int variables = 0;
  int constraints = 0;
  bool warm_started = false;
  // Residuals at the solution (physical units).
  double max_constraint_violation = 0.0;  // Ipopt's unscaled constraint violation
  double complementarity_max_w = 0.0;     // max_i min(P_brk,f + P_brk,r, eps) of (54)
  double mgu_k_split_max_w = 0.0;         // max_i min(P_k+, -P_k-)
  double penalty_s = 0.0;                 // relaxation penalties in the objective
  double fuel_residual_j = 0.0;           // sum P_f dt - Delta E_f; NaN without (36)
  double battery_residual_j = 0.0;        // battery delta - Delta E_b
  double max_grip_usage = 0.0;            // max over nodes and intervals
  int derivative_check_errors = -1;       // -1: not run
  std::string derivative_check_output;    // Ipopt's checker lines (when run)
};

// Primal and dual values of a finished solve, to start the next one (same track sampling,
// variant and switches; other parameters may differ).
struct WarmStart {
  std::vector<double> x, z_l, z_u, lambda;
  std::size_t nodes = 0;
  std::size_t layout_key = 0;  // identifies the NLP layout the vectors belong to
  // Per-interval brake regime of the final phase (empty: no regime fixed; 1 braking,
  // 2 not braking), reused by a warm-started solve.
  std::vector<signed char> brake_regime;
  // The converged lap these values come from: where it lies, its objective (the lap time plus
  // the relaxation penalties) and its fuel price, for the tangent bound of the rising branch
  // (engine/lap/rising_tangent.hpp). valid = false for a solve that did not converge.
  struct Origin {
    bool valid = false;
    double fuel_j = 0.0, battery_delta_j = 0.0, mass_kg = 0.0, battery_init_j = 0.0;
    bool battery_path_bounds = false;
    double objective_s = 0.0;
    double dt_dfuel_s_per_j = 0.0;
  } origin;
  bool empty() const { return x.empty(); }
};

struct LapSolution {
  LapStatus status = LapStatus::kNumericalFailure;
  std::string reason;  // what happened, naming the violated limit when infeasible
  std::vector<FieldProblem> input_problems;  // for kInvalidInput
  std::vector<std::string> warnings;         // e.g. model regimes worth knowing about
  double lap_time_s = 0.0;
  LapTrajectory trajectory;
  LapEnergy energy;
  std::vector<LapEnergy> lap_energy;  // a run of several laps (LapProblem::laps): each lap's
  LapSensitivities sensitivities;
  LapDiagnostics diagnostics;
  WarmStart warm_start;

  bool converged() const {
    return status == LapStatus::kOptimal || status == LapStatus::kAcceptable;
  }
};

}  // namespace pitwall::engine
