#pragma once
// The lap NLP as a SmoothNlp (solved through engine::IpoptAdapter): variable and row layout,
// sparsity built once, exact derivatives from the templated pieces (lap_pieces.hpp), all buffers
// allocated in the constructor so that no callback allocates. Internal to engine/lap; tests use it
// directly to check every derivative block.
#include <cstddef>
#include <tuple>
#include <vector>

#include "engine/lap/lap_pieces.hpp"
#include "engine/model/smooth_nlp.hpp"

namespace pitwall::engine::lap {

// Variables of node i (its speed) and of interval i = [s_i, s_{i+1}] (its controls), stored
// together so that the KKT matrix is banded apart from the periodic wrap and the lap sums.
enum Slot : int { kSlotY, kSlotFa, kSlotFw, kSlotFkp, kSlotFkm, kSlotFb, kSlotEb };

struct NlpLayout {
  int nodes = 0;
  int vars_per_node = 6;  // 7 with battery states E_b (variant battery_path_bounds)
  bool battery_states = false;
  // Row offsets within an interval's block; -1 when absent. With equal MGU-K deploy and harvest
  // limits one row f_k+ - f_k- <= P_max / v_mean (row_deploy_power) bounds both.
  int row_power = 0, row_interval_grip = 1, row_node_grip = 2, row_fuel_power = 3,
      row_deploy_power = 4, row_harvest_power = 5, row_rear_brake = -1, row_brake_balance = -1,
      row_battery_state = -1;
  bool mgu_k_rows_merged = false;
  int rows_per_interval = 6;
  // Lap rows after the interval blocks; -1 when absent.
  int row_fuel = -1, row_deploy = -1, row_harvest = -1, row_battery = -1;
  int n = 0, m = 0;

  int var(int node, int slot) const { return node * vars_per_node + slot; }
  int interval_row(int interval, int offset) const { return interval * rows_per_interval + offset; }
  // Global variable of interval i's local variable (lap_pieces.hpp, Local).
  int local_var(int interval, int local) const {
    if (local == kY0) return var(interval, kSlotY);
    if (local == kY1) return var((interval + 1) % nodes, kSlotY);
    if (local == kYm) return var((interval + nodes - 1) % nodes, kSlotY);
    return var(interval, local - 1);
  }
  // A number that changes whenever the layout does (warm starts must match it).
  std::size_t key() const;
};

// Which rows a layout has.
struct LayoutRows {
  bool battery_states = false;     // E_b node states (37) instead of the lap row (39)
  bool rear_brake = false;         // (23) rear under the balance (51)-(52)
  bool brake_balance = false;      // (55), only once brake regimes are fixed (phase 2)
  bool merged_mgu_k_rows = false;  // one MGU-K power row (equal deploy and harvest limits)
  bool fuel = false, deploy = false, harvest = false, battery = false;  // lap rows
};

// Builds the layout for `nodes` intervals and the given rows.
NlpLayout make_layout(int nodes, const LayoutRows& rows);

// Multipliers of `from`'s rows carried to `to`'s (same nodes and variables): rows that both
// have keep their values, rows only `to` has start at 0. For warm starts between the brake
// phases, whose layouts differ by the (55) rows.
std::vector<double> remap_row_values(const std::vector<double>& values, const NlpLayout& from,
                                     const NlpLayout& to);

// Everything the NLP needs, prepared by lap_solver.cpp.
struct NlpSetup {
  NlpLayout layout;
  Car car;  // effective car; ctx.car is pointed at the NLP's own copy
  PieceContext ctx;
  std::vector<IntervalGeometry> geometry;  // one per interval
  double mass_kg = 0.0;
  std::vector<double> x_l, x_u, g_l, g_u;
  std::vector<double> x0;
  bool warm_start = false;
  std::vector<double> z_l0, z_u0, lambda0;
  // Convexified Hessian (docs/lap-solver.md, "Rising branch"): the energy rows' interval blocks
  // (store -> K, K -> store (31), battery (37)/(39)) enter the Lagrangian's Hessian by their
  // positive semidefinite part until Ipopt's barrier parameter falls to exact_hessian_mu; from
  // then on, exactly. Derivatives of the functions (gradients, Jacobian) are always exact.
  bool convex_energy_hessian = false;
  double exact_hessian_mu = 0.0;
};

template <typename P>
concept LinearPiece = P::kLinear;
template <typename P>
concept EnergyRowPiece = P::kEnergyRow;
template <typename P>
concept ThroughMeanPiece = P::kThroughMean;
template <typename P>
concept QuadraticPiece = P::kQuadratic;
template <typename P>
concept OfSpeedsPiece = P::kOfSpeeds;
template <typename P>
concept OfForcePiece = P::kOfForce;
template <typename P>
concept OfForcesPiece = P::kOfForces;

class LapNlp : public SmoothNlp {
 public:
  explicit LapNlp(NlpSetup setup);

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
  void on_iteration(int iteration, double mu, double inf_pr, double inf_du) override;
  // Whether hessian_values currently convexifies the energy rows' blocks.
  bool convexifying() const { return convexify_; }

  const NlpLayout& layout() const { return setup_.layout; }
  const NlpSetup& setup() const { return setup_; }
  int jacobian_nonzeros() const { return static_cast<int>(jac_rows_.size()); }
  int hessian_nonzeros() const { return static_cast<int>(hess_rows_.size()); }

  // d/dm of the Lagrangian obj_factor * f + lambda^T g at x (f and g do not depend on m
  // elsewhere): the multiplier of the equality m = m0 if m were a variable.
  double mass_derivative(const double* x, const double* lambda, double obj_factor) const;
  // The objective's parts at x: the lap time and the penalty.
  double lap_time(const double* x) const;
  double penalty(const double* x) const;

 private:
  template <typename P>
  struct PieceData {
    using PieceType = P;
    bool active = false;
    bool objective = false;
    int row_offset = -1;         // per-interval row offset, or
    int fixed_row = -1;          // a lap row shared by all intervals
    std::vector<int> vars;       // nodes * K global variables
    std::vector<int> jac_dest;   // nodes * K positions in the Jacobian values
    std::vector<int> hess_dest;  // nodes * K(K+1)/2 positions in the Hessian values
    std::vector<double> val, grad, hess;
    std::array<double, P::K> coef{};  // linear and quadratic pieces: gradient at 0
    double offset = 0.0;              // linear pieces: value at 0
    std::array<double, P::K*(P::K + 1) / 2> quad_hess{};  // quadratic pieces: the Hessian
  };
  using Pieces =
      std::tuple<PieceData<TimePiece>, PieceData<PenaltyPiece>, PieceData<KineticForcePiece>,
                 PieceData<ControlForcePiece>, PieceData<IntervalGripPiece>,
                 PieceData<NodeGripPiece>, PieceData<FuelPowerPiece>, PieceData<MguKPowerPiece<1>>,
                 PieceData<MguKPowerPiece<2>>, PieceData<MguKPowerPiece<3>>,
                 PieceData<RearBrakePiece>, PieceData<BrakeBalancePiece>, PieceData<FuelPiece>,
                 PieceData<DeployPiece>, PieceData<HarvestPiece>, PieceData<BatteryPiece>>;

  void configure_pieces();
  void build_structure();
  template <typename P>
  int piece_row(const PieceData<P>& d, int interval) const {
    if (d.objective) return -1;
    return d.fixed_row >= 0 ? d.fixed_row : setup_.layout.interval_row(interval, d.row_offset);
  }
  void compute_values(const double* x);
  void compute_derivatives(const double* x);
  // Stores piece d's value, gradient and Hessian block at interval i.
  template <typename D, int K>
  static void store(D& d, int i, const Dual2<K>& r);
  template <typename P>
  Dual2<P::K> at_zero(const PieceContext& c) const;
  template <typename F>
  void for_each_piece(F&& f) {
    std::apply([&](auto&... d) { (f(d), ...); }, pieces_);
  }
  template <typename F>
  void for_each_piece(F&& f) const {
    std::apply([&](const auto&... d) { (f(d), ...); }, pieces_);
  }

  NlpSetup setup_;
  Pieces pieces_;
  std::vector<int> jac_rows_, jac_cols_, hess_rows_, hess_cols_;
  std::vector<int> battery_jac_dest_;
  // Shared by the pieces in compute_derivatives (lap_pieces.hpp): each interval's speeds and
  // propulsive force F_p as functions of its (y0, y1).
  std::vector<Speeds<Dual2<2>>> speeds_;
  std::vector<Dual2<2>> force_;
  std::vector<Speeds<double>> speeds_value_;  // the same, values only (compute_values)
  std::vector<double> force_value_;           //
                                              // E_b state terms: 2 per interval (E_i, E_{i+1})
  bool values_valid_ = false, derivatives_valid_ = false;
  bool convexify_ = false;  // setup_.convex_energy_hessian until mu <= exact_hessian_mu
};

}  // namespace pitwall::engine::lap
