#pragma once
// Problem 1 as an Ipopt TNLP. Internal units: energies in MJ, masses in kg, times in s, so that
// every variable and derivative is O(1e-3..1e2).
//
// Variables, per lap i (block of 7 at 7i):  ΔE_f, ΔE_b, T_nom, ΔT_b, E_f[i], E_b[i], m[i]
//            after the last lap (at 7N):      E_f[N+1], E_b[N+1], m[N+1]
// Objective (1): sum_i T_nom[i] + ΔT_b[i]   (= sum T_lap by (57); (65) is tight at the optimum)
// Constraints, per lap i:
//   E_f[i+1] - E_f[i] - ΔE_f[i] = 0                 (3)
//   E_b[i+1] - E_b[i] - ΔE_b[i] = 0                 (7)
//   m[i+1] - m[i] + ΔE_f[i] / H_lhv = 0             (12)
//   T_nom[i] - N_j(ΔE_f, ΔE_b, m, E_b) >= 0          (63), one row per nominal piece
//   ΔT_b[i] - ΔT_j(ΔE_f, ΔE_b, m, E_b) >= 0          (64), one row per correction piece
// Bounds: the initial states (5), (8), (13) are fixed; (4), (6), (9)-(11), ΔT_b >= 0 (64) and
// the map ranges are variable bounds. The Hessian of the Lagrangian couples only each lap's four
// map inputs: 10 lower-triangle entries per lap.
#include <IpTNLP.hpp>

#include <vector>

#include "engine/race/race_problem.hpp"
#include "engine/race/race_solution.hpp"

namespace pitwall::engine::race {

inline constexpr double kMJ = 1e6;  // J per internal energy unit

enum LapVar { kFuel = 0, kBatteryDelta, kNominal, kCorrection, kFuelUsed, kBattery, kMass };
enum EndVar { kEndFuelUsed = 0, kEndBattery, kEndMass };

struct NlpSetup {
  int laps = 0;
  int n = 0;
  int m = 0;
  std::vector<const LapTimeModel*> models;
  std::vector<int> row_offset;  // first constraint row of each lap
  std::vector<int> nominal_rows, correction_rows;
  double mass_per_mj = 0.0;  // 1 MJ / H_lhv in kg
  std::vector<double> x_l, x_u, g_l, g_u;
  std::vector<double> x0, z_l0, z_u0, lambda0;
  bool warm_start = false;
  int nnz_jac = 0;
  int nnz_hess = 0;

  int lap_var(int lap, int var) const { return 7 * lap + var; }
  int end_var(int var) const { return 7 * laps + var; }
  // Index of the variable holding map input k (MapInput order) of lap i.
  int input_var(int lap, int k) const {
    static constexpr int kVar[4] = {kFuel, kBatteryDelta, kMass, kBattery};
    return 7 * lap + kVar[k];
  }
};

// Builds the layout, bounds and a cold initial point for a validated, feasible problem.
NlpSetup build_nlp_setup(const RaceProblem& problem);
// Replaces the start by a warm start; false when its lap count does not fit (then unchanged).
// Laps whose map has other pieces than the warm start's keep its primal values and get default
// epigraph multipliers.
bool apply_warm_start(NlpSetup& setup, const RaceWarmStart& warm);

class RaceNlp : public Ipopt::TNLP {
 public:
  explicit RaceNlp(NlpSetup setup);

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda,
                          Ipopt::Number* lambda) override;
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
              Ipopt::Number& obj_value) override;
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
                   Ipopt::Number* grad_f) override;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
              Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
                  Ipopt::Index nele_jac, Ipopt::Index* iRow, Ipopt::Index* jCol,
                  Ipopt::Number* values) override;
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor,
              Ipopt::Index m, const Ipopt::Number* lambda, bool new_lambda, Ipopt::Index nele_hess,
              Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override;
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                         const Ipopt::Number* g, const Ipopt::Number* lambda,
                         Ipopt::Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override;

  const NlpSetup& setup() const { return s_; }
  bool finalized() const { return finalized_; }
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& z_l() const { return z_l_; }
  const std::vector<double>& z_u() const { return z_u_; }
  const std::vector<double>& lambda() const { return lambda_; }
  double objective() const { return obj_; }
  double dual_infeasibility() const { return dual_inf_; }
  double constraint_violation() const { return constr_viol_; }
  double complementarity() const { return compl_; }

  // The pieces of every lap at x (cached per point).
  const std::vector<LapPieces>& pieces_at(const double* x);

 private:
  void update(const double* x, bool new_x);

  NlpSetup s_;
  std::vector<LapPieces> pieces_;
  std::vector<double> cached_x_;  // the point pieces_ belong to
  bool have_pieces_ = false;
  bool finalized_ = false;
  std::vector<double> x_, z_l_, z_u_, lambda_;
  double obj_ = 0.0;
  double dual_inf_ = 0.0, constr_viol_ = 0.0, compl_ = 0.0;
};

}  // namespace pitwall::engine::race
