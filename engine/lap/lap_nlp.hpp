#pragma once
// The lap NLP as a SmoothNlp (solved through engine::IpoptAdapter): variable and row layout,
// sparsity built once, exact derivatives from the templated pieces (lap_pieces.hpp), all buffers
// allocated in the constructor so that no callback allocates. Internal to engine/lap; tests use it
// directly to check every derivative block.
#include <cstddef>
#include <tuple>
#include <vector>

#include "engine/lap/lap_families.hpp"
#include "engine/lap/lap_pieces.hpp"
#include "engine/model/smooth_nlp.hpp"

namespace pitwall::engine::lap {

// Variables of node i (its speed, and its battery energy with node states) and of interval
// i = [s_i, s_{i+1}] (its controls), stored together so that the KKT matrix is banded apart from
// the periodic wrap and the lap sums.
enum Slot : int { kSlotY, kSlotFa, kSlotFw, kSlotFkp, kSlotFkm, kSlotFb, kSlotEb };

// Variables and rows, the rows generated from the families a problem has (lap_families.hpp) by
// the shared row layout (engine/model/row_families.hpp) with the intervals as its blocks: each
// per-interval family takes one row of every interval's block, in Family order; each per-lap
// family one row after the blocks.
struct NlpLayout {
  RowLayout<Family> families;
  int nodes = 0;
  int vars_per_node = 6;  // 7 with battery states E_b (variant battery_path_bounds)
  bool battery_states = false;
  int rows_per_interval = 0;
  int n = 0, m = 0;
  int laps = 1;  // a run of several laps: nodes / laps per lap (LapProblem::laps)

  int lap_of_interval(int interval) const { return interval / (nodes / laps); }

  bool has(Family f) const { return families.has(f); }
  // The row of family f for `interval` (a per-lap family's one row whatever the interval); -1
  // when the layout does not have f.
  int row(Family f, int interval = 0) const { return families.row(f, interval); }
  // The family of `row`, and its interval (-1 for a lap row).
  Family family_of_row(int row, int* interval) const {
    return families.family_of_row(row, interval);
  }

  int var(int node, int slot) const { return node * vars_per_node + slot; }
  // Global variable of interval i's local variable (lap_pieces.hpp, Local); -1 for a local the
  // interval does not have (E_b at the end of the last interval: E_b(S) is not a variable).
  int local_var(int interval, int local) const {
    if (local == kY0) return var(interval, kSlotY);
    if (local == kY1) return var((interval + 1) % nodes, kSlotY);
    if (local == kYm) return var((interval + nodes - 1) % nodes, kSlotY);
    if (local == kEb0) return var(interval, kSlotEb);
    if (local == kEb1) return interval + 1 < nodes ? var(interval + 1, kSlotEb) : -1;
    return var(interval, local - 1);
  }
  // A number that changes whenever the layout does (warm starts must match it): the row
  // layout's key mixed with the variables' layout.
  std::size_t key() const;
};

NlpLayout make_layout(int nodes, const LayoutRows& rows);

// Multipliers of `from`'s rows carried to `to`'s (same nodes and variables): the rows of the
// families both have keep their values, the rows of families only `to` has start at 0
// (RowLayout::remap_from). For warm starts between the brake phases, whose layouts differ by
// the (55) rows.
std::vector<double> remap_row_values(const std::vector<double>& values, const NlpLayout& from,
                                     const NlpLayout& to);

// Everything the NLP needs, prepared by lap_solver.cpp.
struct NlpSetup {
  NlpLayout layout;
  Car car;  // effective car; ctx.car is pointed at the NLP's own copy
  PieceContext ctx;
  std::vector<IntervalGeometry> geometry;  // one per interval
  double mass_kg = 0.0;
  std::vector<double> interval_mass_kg;     // per interval (LapProblem's); empty: mass_kg
  std::vector<double> fuel_price_s_per_mj;  // per interval (LapProblem's, per MJ); empty: none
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
concept EnergyRowPiece = requires {
  requires P::kEnergyRow;
};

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
  // elsewhere): the multiplier of the equality m = m0 if m were a variable. With a mass per
  // interval, for all of them moving together.
  double mass_derivative(const double* x, const double* lambda, double obj_factor) const;
  // The same for the mass of each interval alone (they sum to mass_derivative).
  std::vector<double> interval_mass_derivatives(const double* x, const double* lambda,
                                                double obj_factor) const;
  double mass_at(int interval) const {
    return setup_.interval_mass_kg.empty()
               ? setup_.mass_kg
               : setup_.interval_mass_kg[static_cast<std::size_t>(interval)];
  }
  // The objective's parts at x: the lap time and the penalty.
  double lap_time(const double* x) const;
  double penalty(const double* x) const;

 private:
  template <typename P>
  struct PieceData {
    using PieceType = P;
    bool active = false;
    bool objective = false;
    std::vector<int> rows;       // nodes: its row at each interval (constraint pieces)
    std::vector<int> vars;       // nodes * K global variables (-1: absent, linear pieces)
    std::vector<int> jac_dest;   // nodes * K positions in the Jacobian values
    std::vector<int> hess_dest;  // nodes * K(K+1)/2 positions in the Hessian values
    std::vector<double> val, grad, hess;
    std::array<double, P::K> coef{};  // linear and quadratic pieces: gradient at 0
    double offset = 0.0;              // linear pieces: value at 0
    std::array<double, P::K*(P::K + 1) / 2> quad_hess{};  // quadratic pieces: the Hessian
  };
  template <typename List>
  struct DataOf;
  template <typename... P>
  struct DataOf<PieceList<P...>> {
    using type = std::tuple<PieceData<P>...>;
  };
  using Pieces = typename DataOf<LapPieceList>::type;

  void configure_pieces();
  void build_structure();
  template <typename P>
  static int piece_row(const PieceData<P>& d, int interval) {
    return d.objective ? -1 : d.rows[interval];
  }
  // The fuel prices' part of the objective at x, added to grad_f when it is not null.
  double fuel_price_term(const double* x, double* grad_f) const;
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
  // Shared by the pieces in compute_derivatives (lap_pieces.hpp): each interval's speeds and
  // propulsive force F_p as functions of its (y0, y1).
  std::vector<Speeds<Dual2<2>>> speeds_;
  std::vector<Dual2<2>> force_;
  std::vector<Speeds<double>> speeds_value_;  // the same, values only (compute_values)
  std::vector<double> force_value_;           //
  bool values_valid_ = false, derivatives_valid_ = false;
  bool convexify_ = false;  // setup_.convex_energy_hessian until mu <= exact_hessian_mu
};

}  // namespace pitwall::engine::lap
