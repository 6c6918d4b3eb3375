#pragma once
// Problem 1 as a SmoothNlp (solved through engine::IpoptAdapter). Internal units: energies in MJ,
// masses in kg, times in s, so that every variable and derivative is O(1e-3..1e2).
//
// Variables, per lap i (block of 7 at 7i):  ΔE_f, ΔE_b, T_nom, ΔT_b, E_f[i], E_b[i], m[i]
//            after the last lap (at 7N):      E_f[N+1], E_b[N+1], m[N+1]
// Objective (1): sum_i T_nom[i] + ΔT_b[i]   (= sum T_lap by (57); (65) is tight at the optimum)
// Constraints, per lap i, in the order of their families (race_families.hpp), a block per lap:
//   E_f[i+1] - E_f[i] - ΔE_f[i] = 0                 (3)
//   E_b[i+1] - E_b[i] - ΔE_b[i] = 0                 (7)
//   m[i+1] - m[i] + ΔE_f[i] / H_lhv = 0             (12)
//   T_nom[i] - N_j(ΔE_f, ΔE_b, m, E_b) >= 0          (63), one row per nominal piece
//   ΔT_b[i] - ΔT_j(ΔE_f, ΔE_b, m, E_b) >= 0          (64), one row per correction piece
// Bounds: the initial states (5), (8), (13) are fixed; (4), (6), (9)-(11), ΔT_b >= 0 (64) and
// the map ranges are variable bounds. The Hessian of the Lagrangian couples only each lap's four
// map inputs: 10 lower-triangle entries per lap.
#include <vector>

#include "engine/model/smooth_nlp.hpp"
#include "engine/race/race_families.hpp"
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
  RaceLayout layout;         // the rows, family by family, a block per lap (race_families.hpp)
  double mass_per_mj = 0.0;  // 1 MJ / H_lhv in kg
  std::vector<double> x_l, x_u, g_l, g_u;
  std::vector<double> x0, z_l0, z_u0, lambda0;
  bool warm_start = false;
  int nnz_jac = 0;
  int nnz_hess = 0;

  int lap_var(int lap, int var) const { return 7 * lap + var; }
  int end_var(int var) const { return 7 * laps + var; }
  int nominal_rows(int lap) const { return layout.count(Family::kNominalEpigraph, lap); }
  int correction_rows(int lap) const { return layout.count(Family::kCorrectionEpigraph, lap); }
  // Index of the variable holding map input k (MapInput order) of lap i.
  int input_var(int lap, int k) const {
    static constexpr int kVar[4] = {kFuel, kBatteryDelta, kMass, kBattery};
    return 7 * lap + kVar[k];
  }
};

// Builds the layout, bounds and a cold initial point for a validated, feasible problem.
NlpSetup build_nlp_setup(const RaceProblem& problem);
// Replaces the start by a warm start; false when its lap count does not fit (then unchanged).
// The row multipliers are carried family by family (RowLayout::remap_from); laps whose map has
// other pieces than the warm start's keep its primal values and balance multipliers and get
// default epigraph multipliers.
bool apply_warm_start(NlpSetup& setup, const RaceWarmStart& warm);

class RaceNlp : public SmoothNlp {
 public:
  explicit RaceNlp(NlpSetup setup);

  // SmoothNlp (engine/model/smooth_nlp.hpp); Ipopt sees it through engine::IpoptAdapter.
  NlpSizes sizes() const override;
  void bounds(double* x_l, double* x_u, double* g_l, double* g_u) const override;
  void starting_point(double* x) const override;
  bool starting_bound_multipliers(double* z_l, double* z_u) const override;
  bool starting_row_multipliers(double* lambda) const override;
  bool objective(const double* x, bool new_x, double& f) override;
  bool objective_gradient(const double* x, bool new_x, double* grad_f) override;
  bool constraints(const double* x, bool new_x, double* g) override;
  void jacobian_structure(int* rows, int* cols) override;
  bool jacobian_values(const double* x, bool new_x, double* values) override;
  void hessian_structure(int* rows, int* cols) override;
  bool hessian_values(const double* x, bool new_x, double obj_factor, const double* lambda,
                      double* values) override;

  const NlpSetup& setup() const { return s_; }

  // The pieces of every lap at x (cached per point).
  const std::vector<LapPieces>& pieces_at(const double* x);

 private:
  void update(const double* x, bool new_x);

  NlpSetup s_;
  std::vector<LapPieces> pieces_;
  std::vector<double> cached_x_;  // the point pieces_ belong to
  bool have_pieces_ = false;
};

}  // namespace pitwall::engine::race
