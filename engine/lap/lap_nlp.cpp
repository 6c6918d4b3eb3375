#include "engine/lap/lap_nlp.hpp"

#include <algorithm>
#include <cstdint>
#include <functional>
#include <type_traits>
#include <utility>

#include <Eigen/Dense>

namespace pitwall::engine::lap {
namespace {

std::uint64_t entry_key(int row, int col) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(row)) << 32) |
         static_cast<std::uint32_t>(col);
}

int find_entry(const std::vector<std::uint64_t>& keys, int row, int col) {
  const auto it = std::lower_bound(keys.begin(), keys.end(), entry_key(row, col));
  return static_cast<int>(it - keys.begin());
}

// A linear piece's value at interval i: its offset plus its coefficients times the variables
// the interval has (vars < 0: a local it lacks, e.g. E_b(S)).
template <typename D>
double linear_value(const D& d, int i, const double* x) {
  constexpr int K = D::PieceType::K;
  double v = d.offset;
  for (int k = 0; k < K; ++k)
    if (const int j = d.vars[i * K + k]; j >= 0) v += d.coef[k] * x[j];
  return v;
}

template <typename P, typename T>
std::array<T, P::K> gather(const std::vector<int>& vars, int interval, const double* x) {
  std::array<T, P::K> a{};
  for (int k = 0; k < P::K; ++k) a[k] = T(x[vars[interval * P::K + k]]);
  return a;
}

// E(y0, y1, u) = G(v_mean(y0, y1), u), the chain rule to second order through the mean speed:
// G is differentiated in (v_mean, u) (input 0 and 1..), v_mean in (y0, y1); E's locals are
// (y0, y1, u). Exact, and about half the work of differentiating E in all K inputs at once.
template <int K>
void lift_through_mean(const Dual2<2>& m, const Dual2<K - 1>& gm, double* grad, double* hess) {
  const double g0 = gm.g[0], h00 = gm.h[0];
  for (int a = 0; a < 2; ++a) grad[a] = g0 * m.g[a];
  for (int j = 1; j < K - 1; ++j) grad[j + 1] = gm.g[j];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b <= a; ++b)
      hess[packed_index(a, b)] = h00 * m.g[a] * m.g[b] + g0 * m.h[packed_index(a, b)];
  for (int j = 1; j < K - 1; ++j) {
    const double hj0 = gm.h[packed_index(j, 0)];
    for (int b = 0; b < 2; ++b) hess[packed_index(j + 1, b)] = hj0 * m.g[b];
    for (int l = 1; l <= j; ++l) hess[packed_index(j + 1, l + 1)] = gm.h[packed_index(j, l)];
  }
}

// d, a function of M inputs, as a function of N >= M inputs: its input a is input at[a].
template <int N, int M>
Dual2<N> embed(const Dual2<M>& d, const std::array<int, M>& at) {
  Dual2<N> r(d.v);
  for (int a = 0; a < M; ++a) {
    r.g[at[a]] = d.g[a];
    for (int b = 0; b <= a; ++b)
      r.h[packed_index(std::max(at[a], at[b]), std::min(at[a], at[b]))] = d.h[packed_index(a, b)];
  }
  return r;
}

// Adds the positive semidefinite part of w * H (H packed, K x K) at dest: the eigenvalues of
// w * H clipped at 0 (the nearest PSD matrix in the Frobenius norm).
template <int K>
void add_psd_part(const double* h, double w, const int* dest, double* values) {
  Eigen::Matrix<double, K, K> a;
  for (int r = 0; r < K; ++r)
    for (int q = 0; q <= r; ++q) a(r, q) = a(q, r) = w * h[packed_index(r, q)];
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, K, K>> es(a);
  const Eigen::Matrix<double, K, 1> ev = es.eigenvalues().cwiseMax(0.0);
  const Eigen::Matrix<double, K, K> b =
      es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
  for (int r = 0; r < K; ++r)
    for (int q = 0; q <= r; ++q) values[dest[packed_index(r, q)]] += b(r, q);
}

}  // namespace

std::size_t NlpLayout::key() const {
  std::size_t h = families.key();
  auto mix = [&](int p) { h = h * 1000003u ^ std::hash<int>{}(p); };
  mix(nodes);
  mix(vars_per_node);
  mix(battery_states ? 1 : 0);
  mix(n);
  return h;
}

NlpLayout make_layout(int nodes, const LayoutRows& rows) {
  NlpLayout l;
  RowLayout<Family>::Extents extent{};
  for (const FamilyDescriptor& d : family_descriptors()) extent[index_of(d.family)] = d.extent;
  // Row counts from the descriptors, which read only the run's laps here.
  FamilyContext counts;
  counts.laps = rows.laps;
  l.families = RowLayout<Family>(nodes, rows.has, extent, [&](Family f, int block) {
    const FamilyDescriptor& d = descriptor(f);
    return d.rows != nullptr ? d.rows(counts, block) : 1;
  });
  l.nodes = nodes;
  l.laps = rows.laps;
  l.battery_states = rows.battery_states;
  l.vars_per_node = rows.battery_states ? 7 : 6;
  l.rows_per_interval = nodes > 0 ? l.families.block_end(0) - l.families.block_begin(0) : 0;
  l.n = nodes * l.vars_per_node;
  l.m = l.families.rows();
  return l;
}

std::vector<double> remap_row_values(const std::vector<double>& values, const NlpLayout& from,
                                     const NlpLayout& to) {
  std::vector<double> out(static_cast<std::size_t>(to.m), 0.0);
  if (from.nodes != to.nodes || values.size() != static_cast<std::size_t>(from.m)) return out;
  to.families.remap_from(from.families, values.data(), out.data(),
                         [](Family, int, int, int) { return 0.0; });
  return out;
}

LapNlp::LapNlp(NlpSetup setup) : setup_(std::move(setup)) {
  setup_.ctx.car = &setup_.car;
  convexify_ = setup_.convex_energy_hessian;
  configure_pieces();
  build_structure();
  speeds_.assign(static_cast<std::size_t>(setup_.layout.nodes), Speeds<Dual2<2>>{});
  force_.assign(static_cast<std::size_t>(setup_.layout.nodes), Dual2<2>());
  speeds_value_.assign(static_cast<std::size_t>(setup_.layout.nodes), Speeds<double>{});
  force_value_.assign(static_cast<std::size_t>(setup_.layout.nodes), 0.0);
}

// A piece's value, gradient and Hessian at the origin of its locals: the constant coefficients
// of a linear piece, the gradient at 0 and the Hessian of a quadratic one.
template <typename P>
Dual2<P::K> LapNlp::at_zero(const PieceContext& c) const {
  std::array<Dual2<P::K>, P::K> zero;
  for (int k = 0; k < P::K; ++k) zero[k] = Dual2<P::K>::input(0.0, k);
  return P::eval(zero, c, setup_.geometry[0], setup_.mass_kg);
}

void LapNlp::configure_pieces() {
  const NlpLayout& l = setup_.layout;
  const int nodes = l.nodes;
  const PieceContext& c = setup_.ctx;
  for_each_piece([&](auto& d) {
    using D = std::remove_reference_t<decltype(d)>;
    using P = typename D::PieceType;
    d.objective = P::kFamily == kObjective;
    if constexpr (P::kFamily == kObjective) {
      if constexpr (requires { P::active(c); })
        d.active = P::active(c);
      else
        d.active = true;
    } else {
      d.active = l.has(P::kFamily);
    }
    if (!d.active) return;
    constexpr int K = P::K;
    constexpr int KK = K * (K + 1) / 2;
    if (!d.objective) {
      // A family with a row per lap (the per-lap energy limits of a run): the interval's lap's.
      const bool per_lap = l.families.extent(P::kFamily) == RowExtent::kPerProblem &&
                           l.families.count(P::kFamily) == l.laps && l.laps > 1;
      d.rows.resize(static_cast<std::size_t>(nodes));
      for (int i = 0; i < nodes; ++i)
        d.rows[i] = l.families.row(P::kFamily, i, per_lap ? l.lap_of_interval(i) : 0);
    }
    d.vars.resize(static_cast<std::size_t>(nodes) * K);
    for (int i = 0; i < nodes; ++i)
      for (int k = 0; k < K; ++k) d.vars[i * K + k] = l.local_var(i, P::locals[k]);
    d.val.assign(nodes, 0.0);
    if constexpr (P::kKind == PieceKind::kLinear) {
      // Constant gradient and offset, from the same function the row is defined by.
      const Dual2<K> r = at_zero<P>(c);
      for (int k = 0; k < K; ++k) d.coef[k] = r.g[k];
      d.offset = r.v;
    } else {
      d.grad.assign(static_cast<std::size_t>(nodes) * K, 0.0);
      d.hess.assign(static_cast<std::size_t>(nodes) * KK, 0.0);
      if constexpr (P::kKind == PieceKind::kQuadratic) {
        // Gradient at 0 and the constant Hessian, from the same function; every node's block
        // is that Hessian, set here once.
        const Dual2<K> r = at_zero<P>(c);
        for (int k = 0; k < K; ++k) d.coef[k] = r.g[k];
        d.quad_hess = r.h;
        for (int i = 0; i < nodes; ++i) std::copy(r.h.begin(), r.h.end(), d.hess.begin() + i * KK);
      }
    }
  });
}

void LapNlp::build_structure() {
  const NlpLayout& l = setup_.layout;
  const int nodes = l.nodes;
  std::vector<std::uint64_t> jac, hess;
  for_each_piece([&](auto& d) {
    using P = typename std::remove_reference_t<decltype(d)>::PieceType;
    if (!d.active) return;
    constexpr int K = P::K;
    for (int i = 0; i < nodes; ++i) {
      const int row = piece_row(d, i);
      for (int k = 0; k < K; ++k) {
        if (row >= 0 && d.vars[i * K + k] >= 0) jac.push_back(entry_key(row, d.vars[i * K + k]));
      }
      if constexpr (P::kKind != PieceKind::kLinear) {
        for (int a = 0; a < K; ++a)
          for (int b = 0; b <= a; ++b) {
            const int ga = d.vars[i * K + a], gb = d.vars[i * K + b];
            hess.push_back(entry_key(std::max(ga, gb), std::min(ga, gb)));
          }
      }
    }
  });
  std::sort(jac.begin(), jac.end());
  jac.erase(std::unique(jac.begin(), jac.end()), jac.end());
  std::sort(hess.begin(), hess.end());
  hess.erase(std::unique(hess.begin(), hess.end()), hess.end());
  for (auto key : jac) {
    jac_rows_.push_back(static_cast<int>(key >> 32));
    jac_cols_.push_back(static_cast<int>(key & 0xffffffffu));
  }
  for (auto key : hess) {
    hess_rows_.push_back(static_cast<int>(key >> 32));
    hess_cols_.push_back(static_cast<int>(key & 0xffffffffu));
  }
  for_each_piece([&](auto& d) {
    using P = typename std::remove_reference_t<decltype(d)>::PieceType;
    if (!d.active) return;
    constexpr int K = P::K;
    if (!d.objective) {
      d.jac_dest.resize(static_cast<std::size_t>(nodes) * K);
      for (int i = 0; i < nodes; ++i)
        for (int k = 0; k < K; ++k)
          d.jac_dest[i * K + k] =
              d.vars[i * K + k] < 0 ? -1 : find_entry(jac, piece_row(d, i), d.vars[i * K + k]);
    }
    if constexpr (P::kKind != PieceKind::kLinear) {
      d.hess_dest.resize(static_cast<std::size_t>(nodes) * K * (K + 1) / 2);
      for (int i = 0; i < nodes; ++i)
        for (int a = 0; a < K; ++a)
          for (int b = 0; b <= a; ++b) {
            const int ga = d.vars[i * K + a], gb = d.vars[i * K + b];
            d.hess_dest[i * K * (K + 1) / 2 + packed_index(a, b)] =
                find_entry(hess, std::max(ga, gb), std::min(ga, gb));
          }
    }
  });
}

// flatten: inline the model functions (engine/model/physics.hpp, lap_model.hpp) into the
// evaluation loops, which GCC's size heuristics otherwise keep out of line for Dual2 arguments;
// measured 13 % fewer instructions in compute_derivatives, 6 % in compute_values.
[[gnu::flatten]] void LapNlp::compute_values(const double* x) {
  const NlpLayout& l = setup_.layout;
  const int nodes = l.nodes;
  const PieceContext& c = setup_.ctx;
  // The speeds and F_p of each interval once, shared as in compute_derivatives: the same
  // expressions as each piece's eval, so the same values.
  for (int i = 0; i < nodes; ++i) {
    const auto s = speeds(x[l.local_var(i, kY0)], x[l.local_var(i, kY1)], c);
    speeds_value_[i] = s;
    force_value_[i] = propulsive_force_n(*c.car, setup_.geometry[i], s.v0, s.v1, mass_at(i));
  }
  for_each_piece([&](auto& d) {
    using P = typename std::remove_reference_t<decltype(d)>::PieceType;
    if (!d.active) return;
    constexpr int K = P::K;
    for (int i = 0; i < nodes; ++i) {
      const IntervalGeometry& g = setup_.geometry[i];
      if constexpr (P::kKind == PieceKind::kLinear) {
        d.val[i] = linear_value(d, i, x);
      } else if constexpr (P::kKind == PieceKind::kOfSpeeds) {
        d.val[i] = P::of_speeds(speeds_value_[i], g);
      } else if constexpr (P::kKind == PieceKind::kOfForce) {
        d.val[i] = P::of_force(force_value_[i], speeds_value_[i], c, g, mass_at(i));
      } else if constexpr (P::kKind == PieceKind::kOfForces) {
        const double v0 = speeds_value_[i].v0;
        const double vm = sqrt(c.sc.v2 * x[d.vars[i * K]]);
        const double f_prev = propulsive_force_n(*c.car, g.previous(), vm, v0, mass_at(i));
        d.val[i] = P::of_forces(f_prev, force_value_[i], v0, c, g, mass_at(i));
      } else if constexpr (P::kKind == PieceKind::kThroughMean) {
        std::array<double, K - 2> u;
        for (int k = 0; k < K - 2; ++k) u[k] = x[d.vars[i * K + k + 2]];
        d.val[i] = P::of_mean(speeds_value_[i].mean, u, c, g);
      } else {
        static_assert(P::kKind == PieceKind::kQuadratic);
        const auto a = gather<P, double>(d.vars, i, x);
        d.val[i] = P::eval(a, setup_.ctx, setup_.geometry[i], mass_at(i));
      }
    }
  });
  values_valid_ = true;
}

template <typename D, int K>
void LapNlp::store(D& d, int i, const Dual2<K>& r) {
  static_assert(K == D::PieceType::K);
  d.val[i] = r.v;
  std::copy(r.g.begin(), r.g.end(), d.grad.begin() + i * K);
  std::copy(r.h.begin(), r.h.end(), d.hess.begin() + i * r.kPacked);
}

// flatten: see compute_values.
[[gnu::flatten]] void LapNlp::compute_derivatives(const double* x) {
  const NlpLayout& l = setup_.layout;
  const int nodes = l.nodes;
  const PieceContext& c = setup_.ctx;
  for (int i = 0; i < nodes; ++i) {
    const auto s = speeds(Dual2<2>::input(x[l.local_var(i, kY0)], 0),
                          Dual2<2>::input(x[l.local_var(i, kY1)], 1), c);
    speeds_[i] = s;
    force_[i] = propulsive_force_n(*c.car, setup_.geometry[i], s.v0, s.v1, mass_at(i));
  }
  for_each_piece([&](auto& d) {
    using P = typename std::remove_reference_t<decltype(d)>::PieceType;
    if (!d.active) return;
    constexpr int K = P::K;
    constexpr int KK = K * (K + 1) / 2;
    for (int i = 0; i < nodes; ++i) {
      if constexpr (P::kKind == PieceKind::kLinear) {
        d.val[i] = linear_value(d, i, x);
      } else if constexpr (P::kKind == PieceKind::kQuadratic) {
        // Gradient coef + H x of the exact quadratic (coef and H from configure_pieces).
        const auto a = gather<P, double>(d.vars, i, x);
        d.val[i] = P::eval(a, setup_.ctx, setup_.geometry[i], mass_at(i));
        double* grad = d.grad.data() + i * K;
        for (int r = 0; r < K; ++r) {
          double s = d.coef[r];
          for (int q = 0; q < K; ++q)
            s += d.quad_hess[packed_index(std::max(r, q), std::min(r, q))] * a[q];
          grad[r] = s;
        }
      } else if constexpr (P::kKind == PieceKind::kOfSpeeds) {
        store(d, i, P::of_speeds(speeds_[i], setup_.geometry[i]));
      } else if constexpr (P::kKind == PieceKind::kOfForce) {
        store(d, i, P::of_force(force_[i], speeds_[i], c, setup_.geometry[i], mass_at(i)));
      } else if constexpr (P::kKind == PieceKind::kOfForces) {
        // Locals (y_m, y0, y1): this interval's force and v0 are shared (in (y0, y1)); the
        // previous interval's force law at (v_m, v0) is evaluated here in (y_m, y0).
        const Dual2<2> vm = sqrt(c.sc.v2 * Dual2<2>::input(x[d.vars[i * K]], 0));
        const Dual2<2> v0 = sqrt(c.sc.v2 * Dual2<2>::input(x[d.vars[i * K + 1]], 1));
        const Dual2<2> f_prev =
            propulsive_force_n(*c.car, setup_.geometry[i].previous(), vm, v0, mass_at(i));
        store(d, i,
              P::of_forces(embed<3>(f_prev, {0, 1}), embed<3>(force_[i], {1, 2}),
                           embed<3>(speeds_[i].v0, {1, 2}), c, setup_.geometry[i], mass_at(i)));
      } else {
        static_assert(P::kKind == PieceKind::kThroughMean);
        constexpr int N = K - 1;  // v_mean and the controls
        const Dual2<2>& m = speeds_[i].mean;
        if constexpr (requires { P::of_mean_derivatives; }) {
          // Written-out derivatives (lap_pieces.hpp); the value from the model function itself.
          std::array<double, N - 1> ud;
          for (int k = 0; k < N - 1; ++k) ud[k] = x[d.vars[i * K + k + 2]];
          d.val[i] = P::of_mean(m.v, ud, c, setup_.geometry[i]);
          lift_through_mean<K>(m, P::of_mean_derivatives(m.v, ud, c, setup_.geometry[i]),
                               d.grad.data() + i * K, d.hess.data() + i * KK);
        } else {
          std::array<Dual2<N>, N - 1> u;
          for (int k = 0; k < N - 1; ++k) u[k] = Dual2<N>::input(x[d.vars[i * K + k + 2]], k + 1);
          const Dual2<N> r = P::of_mean(Dual2<N>::input(m.v, 0), u, c, setup_.geometry[i]);
          d.val[i] = r.v;
          lift_through_mean<K>(m, r, d.grad.data() + i * K, d.hess.data() + i * KK);
        }
      }
    }
  });
  values_valid_ = true;
  derivatives_valid_ = true;
}

NlpSizes LapNlp::sizes() const {
  return {setup_.layout.n, setup_.layout.m, static_cast<int>(jac_rows_.size()),
          static_cast<int>(hess_rows_.size())};
}

void LapNlp::bounds(double* x_l, double* x_u, double* g_l, double* g_u) const {
  const int n = setup_.layout.n, m = setup_.layout.m;
  std::copy(setup_.x_l.begin(), setup_.x_l.begin() + n, x_l);
  std::copy(setup_.x_u.begin(), setup_.x_u.begin() + n, x_u);
  std::copy(setup_.g_l.begin(), setup_.g_l.begin() + m, g_l);
  std::copy(setup_.g_u.begin(), setup_.g_u.begin() + m, g_u);
}

void LapNlp::starting_point(double* x) const {
  std::copy(setup_.x0.begin(), setup_.x0.begin() + setup_.layout.n, x);
}

bool LapNlp::starting_bound_multipliers(double* z_l, double* z_u) const {
  if (!setup_.warm_start) return false;
  const int n = setup_.layout.n;
  std::copy(setup_.z_l0.begin(), setup_.z_l0.begin() + n, z_l);
  std::copy(setup_.z_u0.begin(), setup_.z_u0.begin() + n, z_u);
  return true;
}

bool LapNlp::starting_row_multipliers(double* lambda) const {
  if (!setup_.warm_start) return false;
  std::copy(setup_.lambda0.begin(), setup_.lambda0.begin() + setup_.layout.m, lambda);
  return true;
}

bool LapNlp::objective(const double* x, bool new_x, double& obj_value) {
  if (new_x) values_valid_ = derivatives_valid_ = false;
  if (!values_valid_) compute_values(x);
  double f = 0.0;
  for_each_piece([&](const auto& d) {
    if (!d.active || !d.objective) return;
    for (double v : d.val) f += v;
  });
  obj_value = f + fuel_price_term(x, nullptr);
  return true;
}

// sum_i price_i E_f,i: each interval's fuel energy (f_a + f_w) ds (FuelPiece, in MJ) at its
// price (s per MJ); linear, so it adds to the gradient and nothing to the Hessian.
double LapNlp::fuel_price_term(const double* x, double* grad_f) const {
  const std::vector<double>& price = setup_.fuel_price_s_per_mj;
  if (price.empty()) return 0.0;
  const NlpLayout& l = setup_.layout;
  const Scales& sc = setup_.ctx.sc;
  double total = 0.0;
  for (int i = 0; i < l.nodes; ++i) {
    const double per_unit = price[static_cast<std::size_t>(i)] * sc.f_n *
                            setup_.geometry[static_cast<std::size_t>(i)].ds_m / sc.e_j;
    const int fa = l.var(i, kSlotFa), fw = l.var(i, kSlotFw);
    total += per_unit * (x[fa] + x[fw]);
    if (grad_f != nullptr) {
      grad_f[fa] += per_unit;
      grad_f[fw] += per_unit;
    }
  }
  return total;
}

bool LapNlp::objective_gradient(const double* x, bool new_x, double* grad_f) {
  if (new_x) values_valid_ = derivatives_valid_ = false;
  if (!derivatives_valid_) compute_derivatives(x);
  std::fill(grad_f, grad_f + setup_.layout.n, 0.0);
  for_each_piece([&](const auto& d) {
    using P = typename std::remove_reference_t<decltype(d)>::PieceType;
    if (!d.active || !d.objective) return;
    if constexpr (P::kKind != PieceKind::kLinear) {
      for (std::size_t k = 0; k < d.vars.size(); ++k) grad_f[d.vars[k]] += d.grad[k];
    }
  });
  fuel_price_term(x, grad_f);
  return true;
}

bool LapNlp::constraints(const double* x, bool new_x, double* g) {
  if (new_x) values_valid_ = derivatives_valid_ = false;
  if (!values_valid_) compute_values(x);
  std::fill(g, g + setup_.layout.m, 0.0);
  const NlpLayout& l = setup_.layout;
  for_each_piece([&](const auto& d) {
    if (!d.active || d.objective) return;
    for (int i = 0; i < l.nodes; ++i) g[piece_row(d, i)] += d.val[i];
  });
  return true;
}

void LapNlp::jacobian_structure(int* rows, int* cols) {
  std::copy(jac_rows_.begin(), jac_rows_.end(), rows);
  std::copy(jac_cols_.begin(), jac_cols_.end(), cols);
}

bool LapNlp::jacobian_values(const double* x, bool new_x, double* values) {
  if (new_x) values_valid_ = derivatives_valid_ = false;
  if (!derivatives_valid_) compute_derivatives(x);
  std::fill(values, values + jac_rows_.size(), 0.0);
  const int nodes = setup_.layout.nodes;
  for_each_piece([&](const auto& d) {
    using P = typename std::remove_reference_t<decltype(d)>::PieceType;
    if (!d.active || d.objective) return;
    constexpr int K = P::K;
    for (int i = 0; i < nodes; ++i) {
      for (int k = 0; k < K; ++k) {
        if constexpr (P::kKind == PieceKind::kLinear) {
          if (d.jac_dest[i * K + k] >= 0) values[d.jac_dest[i * K + k]] += d.coef[k];
        } else {
          values[d.jac_dest[i * K + k]] += d.grad[i * K + k];
        }
      }
    }
  });
  return true;
}

void LapNlp::hessian_structure(int* rows, int* cols) {
  std::copy(hess_rows_.begin(), hess_rows_.end(), rows);
  std::copy(hess_cols_.begin(), hess_cols_.end(), cols);
}

bool LapNlp::hessian_values(const double* x, bool new_x, double obj_factor, const double* lambda,
                            double* values) {
  if (new_x) values_valid_ = derivatives_valid_ = false;
  if (!derivatives_valid_) compute_derivatives(x);
  std::fill(values, values + hess_rows_.size(), 0.0);
  const int nodes = setup_.layout.nodes;
  for_each_piece([&](const auto& d) {
    using P = typename std::remove_reference_t<decltype(d)>::PieceType;
    if (!d.active) return;
    if constexpr (P::kKind != PieceKind::kLinear) {
      constexpr int KK = P::K * (P::K + 1) / 2;
      for (int i = 0; i < nodes; ++i) {
        const double w = d.objective ? obj_factor : lambda[piece_row(d, i)];
        if (w == 0.0) continue;
        const double* h = d.hess.data() + i * KK;
        const int* dest = d.hess_dest.data() + i * KK;
        if constexpr (EnergyRowPiece<P>) {
          if (convexify_) {
            add_psd_part<P::K>(h, w, dest, values);
            continue;
          }
        }
        for (int k = 0; k < KK; ++k) values[dest[k]] += w * h[k];
      }
    }
  });
  return true;
}

void LapNlp::on_iteration(int, double mu, double, double) {
  // The last barrier problem(s) are solved with the exact Hessian: the convexified one converges
  // only linearly near the solution (docs/lap-solver.md, "Rising branch").
  if (convexify_ && mu <= setup_.exact_hessian_mu) convexify_ = false;
}

double LapNlp::mass_derivative(const double* x, const double* lambda, double obj_factor) const {
  const std::vector<double> each = interval_mass_derivatives(x, lambda, obj_factor);
  double total = 0.0;
  for (double d : each) total += d;
  return total;
}

std::vector<double> LapNlp::interval_mass_derivatives(const double* x, const double* lambda,
                                                      double obj_factor) const {
  using D = Dual2<1>;
  const int nodes = setup_.layout.nodes;
  std::vector<double> out(static_cast<std::size_t>(nodes), 0.0);
  for_each_piece([&](const auto& d) {
    using P = typename std::remove_reference_t<decltype(d)>::PieceType;
    if (!d.active) return;
    if constexpr (P::kKind != PieceKind::kLinear) {
      for (int i = 0; i < nodes; ++i) {
        const auto a = gather<P, D>(d.vars, i, x);
        const D r = P::eval(a, setup_.ctx, setup_.geometry[i], D::input(mass_at(i), 0));
        const double w = d.objective ? obj_factor : lambda[piece_row(d, i)];
        out[static_cast<std::size_t>(i)] += w * r.g[0];
      }
    }
  });
  return out;
}

double LapNlp::lap_time(const double* x) const {
  const auto& d = std::get<PieceData<TimePiece>>(pieces_);
  double t = 0.0;
  for (int i = 0; i < setup_.layout.nodes; ++i)
    t += TimePiece::eval(gather<TimePiece, double>(d.vars, i, x), setup_.ctx, setup_.geometry[i],
                         mass_at(i));
  return t;
}

double LapNlp::penalty(const double* x) const {
  const auto& d = std::get<PieceData<PenaltyPiece>>(pieces_);
  if (!d.active) return 0.0;
  double t = 0.0;
  for (int i = 0; i < setup_.layout.nodes; ++i)
    t += PenaltyPiece::eval(gather<PenaltyPiece, double>(d.vars, i, x), setup_.ctx,
                            setup_.geometry[i], mass_at(i));
  return t;
}

}  // namespace pitwall::engine::lap
