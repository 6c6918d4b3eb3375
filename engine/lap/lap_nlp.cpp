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
  std::size_t h = std::hash<int>{}(nodes);
  const int parts[] = {vars_per_node,
                       battery_states ? 1 : 0,
                       row_brake_balance,
                       row_battery_state,
                       row_harvest_power,
                       row_rear_brake,
                       rows_per_interval,
                       row_fuel,
                       row_deploy,
                       row_harvest,
                       row_battery,
                       n,
                       m};
  for (int p : parts) h = h * 1000003u ^ std::hash<int>{}(p);
  return h;
}

NlpLayout make_layout(int nodes, const LayoutRows& rows) {
  NlpLayout l;
  l.nodes = nodes;
  l.battery_states = rows.battery_states;
  l.vars_per_node = rows.battery_states ? 7 : 6;
  l.mgu_k_rows_merged = rows.merged_mgu_k_rows;
  int next = 5;
  l.row_harvest_power = rows.merged_mgu_k_rows ? -1 : next++;
  l.row_rear_brake = rows.rear_brake ? next++ : -1;
  l.row_brake_balance = rows.brake_balance ? next++ : -1;
  l.row_battery_state = rows.battery_states ? next++ : -1;
  l.rows_per_interval = next;
  int row = nodes * l.rows_per_interval;
  if (rows.fuel) l.row_fuel = row++;
  if (rows.deploy) l.row_deploy = row++;
  if (rows.harvest) l.row_harvest = row++;
  if (rows.battery && !rows.battery_states) l.row_battery = row++;
  l.n = nodes * l.vars_per_node;
  l.m = row;
  return l;
}

std::vector<double> remap_row_values(const std::vector<double>& values, const NlpLayout& from,
                                     const NlpLayout& to) {
  std::vector<double> out(static_cast<std::size_t>(to.m), 0.0);
  if (from.nodes != to.nodes || values.size() != static_cast<std::size_t>(from.m)) return out;
  constexpr int NlpLayout::*kIntervalRows[] = {
      &NlpLayout::row_power,      &NlpLayout::row_interval_grip, &NlpLayout::row_node_grip,
      &NlpLayout::row_fuel_power, &NlpLayout::row_deploy_power,  &NlpLayout::row_harvest_power,
      &NlpLayout::row_rear_brake, &NlpLayout::row_brake_balance, &NlpLayout::row_battery_state};
  for (const auto row : kIntervalRows) {
    if (from.*row < 0 || to.*row < 0) continue;
    for (int i = 0; i < to.nodes; ++i)
      out[to.interval_row(i, to.*row)] = values[from.interval_row(i, from.*row)];
  }
  constexpr int NlpLayout::*kLapRows[] = {&NlpLayout::row_fuel, &NlpLayout::row_deploy,
                                          &NlpLayout::row_harvest, &NlpLayout::row_battery};
  for (const auto row : kLapRows)
    if (from.*row >= 0 && to.*row >= 0) out[to.*row] = values[from.*row];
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
  auto configure = [&](auto& d, bool active, bool objective, int row_offset, int fixed_row) {
    d.active = active;
    d.objective = objective;
    d.row_offset = row_offset;
    d.fixed_row = fixed_row;
  };
  auto& p = pieces_;
  const PieceContext& c = setup_.ctx;
  configure(std::get<PieceData<TimePiece>>(p), true, true, -1, -1);
  configure(std::get<PieceData<PenaltyPiece>>(p),
            c.mgu_k_split_weight > 0.0 || c.control_regularization > 0.0, true, -1, -1);
  configure(std::get<PieceData<KineticForcePiece>>(p), true, false, l.row_power, -1);
  configure(std::get<PieceData<ControlForcePiece>>(p), true, false, l.row_power, -1);
  configure(std::get<PieceData<FuelPowerPiece>>(p), true, false, l.row_fuel_power, -1);
  configure(std::get<PieceData<MguKPowerPiece<1>>>(p), !l.mgu_k_rows_merged, false,
            l.row_deploy_power, -1);
  configure(std::get<PieceData<MguKPowerPiece<2>>>(p), !l.mgu_k_rows_merged, false,
            l.row_harvest_power, -1);
  configure(std::get<PieceData<MguKPowerPiece<3>>>(p), l.mgu_k_rows_merged, false,
            l.row_deploy_power, -1);
  configure(std::get<PieceData<IntervalGripPiece>>(p), true, false, l.row_interval_grip, -1);
  configure(std::get<PieceData<NodeGripPiece>>(p), true, false, l.row_node_grip, -1);
  configure(std::get<PieceData<RearBrakePiece>>(p), l.row_rear_brake >= 0, false, l.row_rear_brake,
            -1);
  configure(std::get<PieceData<BrakeBalancePiece>>(p), l.row_brake_balance >= 0, false,
            l.row_brake_balance, -1);
  configure(std::get<PieceData<FuelPiece>>(p), l.row_fuel >= 0, false, -1, l.row_fuel);
  configure(std::get<PieceData<DeployPiece>>(p), l.row_deploy >= 0, false, -1, l.row_deploy);
  configure(std::get<PieceData<HarvestPiece>>(p), l.row_harvest >= 0, false, -1, l.row_harvest);
  if (l.battery_states) {
    configure(std::get<PieceData<BatteryPiece>>(p), true, false, l.row_battery_state, -1);
  } else {
    configure(std::get<PieceData<BatteryPiece>>(p), l.row_battery >= 0, false, -1, l.row_battery);
  }

  for_each_piece([&](auto& d) {
    using D = std::remove_reference_t<decltype(d)>;
    using P = typename D::PieceType;
    if (!d.active) return;
    constexpr int K = P::K;
    constexpr int KK = K * (K + 1) / 2;
    d.vars.resize(static_cast<std::size_t>(nodes) * K);
    for (int i = 0; i < nodes; ++i)
      for (int k = 0; k < K; ++k) d.vars[i * K + k] = l.local_var(i, P::locals[k]);
    d.val.assign(nodes, 0.0);
    if constexpr (LinearPiece<P>) {
      // Constant gradient and offset, from the same function the row is defined by.
      const Dual2<K> r = at_zero<P>(c);
      for (int k = 0; k < K; ++k) d.coef[k] = r.g[k];
      d.offset = r.v;
    } else {
      d.grad.assign(static_cast<std::size_t>(nodes) * K, 0.0);
      d.hess.assign(static_cast<std::size_t>(nodes) * KK, 0.0);
      if constexpr (QuadraticPiece<P>) {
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
        if (row >= 0) jac.push_back(entry_key(row, d.vars[i * K + k]));
      }
      if constexpr (!LinearPiece<P>) {
        for (int a = 0; a < K; ++a)
          for (int b = 0; b <= a; ++b) {
            const int ga = d.vars[i * K + a], gb = d.vars[i * K + b];
            hess.push_back(entry_key(std::max(ga, gb), std::min(ga, gb)));
          }
      }
    }
  });
  if (l.battery_states) {
    for (int i = 0; i < nodes; ++i) {
      const int row = l.interval_row(i, l.row_battery_state);
      jac.push_back(entry_key(row, l.var(i, kSlotEb)));
      if (i + 1 < nodes) jac.push_back(entry_key(row, l.var(i + 1, kSlotEb)));
    }
  }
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
          d.jac_dest[i * K + k] = find_entry(jac, piece_row(d, i), d.vars[i * K + k]);
    }
    if constexpr (!LinearPiece<P>) {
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
  if (l.battery_states) {
    battery_jac_dest_.assign(static_cast<std::size_t>(nodes) * 2, -1);
    for (int i = 0; i < nodes; ++i) {
      const int row = l.interval_row(i, l.row_battery_state);
      battery_jac_dest_[2 * i] = find_entry(jac, row, l.var(i, kSlotEb));
      if (i + 1 < nodes) battery_jac_dest_[2 * i + 1] = find_entry(jac, row, l.var(i + 1, kSlotEb));
    }
  }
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
    force_value_[i] = propulsive_force_n(*c.car, setup_.geometry[i], s.v0, s.v1, setup_.mass_kg);
  }
  for_each_piece([&](auto& d) {
    using P = typename std::remove_reference_t<decltype(d)>::PieceType;
    if (!d.active) return;
    constexpr int K = P::K;
    for (int i = 0; i < nodes; ++i) {
      const IntervalGeometry& g = setup_.geometry[i];
      if constexpr (LinearPiece<P>) {
        double v = d.offset;
        for (int k = 0; k < K; ++k) v += d.coef[k] * x[d.vars[i * K + k]];
        d.val[i] = v;
      } else if constexpr (OfSpeedsPiece<P>) {
        d.val[i] = P::of_speeds(speeds_value_[i], g);
      } else if constexpr (OfForcePiece<P>) {
        d.val[i] = P::of_force(force_value_[i], speeds_value_[i], c, g, setup_.mass_kg);
      } else if constexpr (OfForcesPiece<P>) {
        const double v0 = speeds_value_[i].v0;
        const double vm = sqrt(c.sc.v2 * x[d.vars[i * K]]);
        const double f_prev = propulsive_force_n(*c.car, g.previous(), vm, v0, setup_.mass_kg);
        d.val[i] = P::of_forces(f_prev, force_value_[i], v0, c, g, setup_.mass_kg);
      } else if constexpr (ThroughMeanPiece<P>) {
        std::array<double, K - 2> u;
        for (int k = 0; k < K - 2; ++k) u[k] = x[d.vars[i * K + k + 2]];
        d.val[i] = P::of_mean(speeds_value_[i].mean, u, c, g);
      } else {
        const auto a = gather<P, double>(d.vars, i, x);
        d.val[i] = P::eval(a, setup_.ctx, setup_.geometry[i], setup_.mass_kg);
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
    force_[i] = propulsive_force_n(*c.car, setup_.geometry[i], s.v0, s.v1, setup_.mass_kg);
  }
  for_each_piece([&](auto& d) {
    using P = typename std::remove_reference_t<decltype(d)>::PieceType;
    if (!d.active) return;
    constexpr int K = P::K;
    constexpr int KK = K * (K + 1) / 2;
    for (int i = 0; i < nodes; ++i) {
      if constexpr (LinearPiece<P>) {
        double v = d.offset;
        for (int k = 0; k < K; ++k) v += d.coef[k] * x[d.vars[i * K + k]];
        d.val[i] = v;
      } else if constexpr (QuadraticPiece<P>) {
        // Gradient coef + H x of the exact quadratic (coef and H from configure_pieces).
        const auto a = gather<P, double>(d.vars, i, x);
        d.val[i] = P::eval(a, setup_.ctx, setup_.geometry[i], setup_.mass_kg);
        double* grad = d.grad.data() + i * K;
        for (int r = 0; r < K; ++r) {
          double s = d.coef[r];
          for (int q = 0; q < K; ++q)
            s += d.quad_hess[packed_index(std::max(r, q), std::min(r, q))] * a[q];
          grad[r] = s;
        }
      } else if constexpr (OfSpeedsPiece<P>) {
        static_assert(P::locals[0] == kY0 && P::locals[1] == kY1);
        store(d, i, P::of_speeds(speeds_[i], setup_.geometry[i]));
      } else if constexpr (OfForcePiece<P>) {
        static_assert(P::locals[0] == kY0 && P::locals[1] == kY1);
        store(d, i, P::of_force(force_[i], speeds_[i], c, setup_.geometry[i], setup_.mass_kg));
      } else if constexpr (OfForcesPiece<P>) {
        // Locals (y_m, y0, y1): this interval's force and v0 are shared (in (y0, y1)); the
        // previous interval's force law at (v_m, v0) is evaluated here in (y_m, y0).
        static_assert(P::locals[0] == kYm && P::locals[1] == kY0 && P::locals[2] == kY1);
        const Dual2<2> vm = sqrt(c.sc.v2 * Dual2<2>::input(x[d.vars[i * K]], 0));
        const Dual2<2> v0 = sqrt(c.sc.v2 * Dual2<2>::input(x[d.vars[i * K + 1]], 1));
        const Dual2<2> f_prev =
            propulsive_force_n(*c.car, setup_.geometry[i].previous(), vm, v0, setup_.mass_kg);
        store(d, i,
              P::of_forces(embed<3>(f_prev, {0, 1}), embed<3>(force_[i], {1, 2}),
                           embed<3>(speeds_[i].v0, {1, 2}), c, setup_.geometry[i], setup_.mass_kg));
      } else if constexpr (ThroughMeanPiece<P>) {
        static_assert(P::locals[0] == kY0 && P::locals[1] == kY1);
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
      } else {
        std::array<Dual2<K>, K> a;
        for (int k = 0; k < K; ++k) a[k] = Dual2<K>::input(x[d.vars[i * K + k]], k);
        store(d, i, P::eval(a, setup_.ctx, setup_.geometry[i], setup_.mass_kg));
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
  obj_value = f;
  return true;
}

bool LapNlp::objective_gradient(const double* x, bool new_x, double* grad_f) {
  if (new_x) values_valid_ = derivatives_valid_ = false;
  if (!derivatives_valid_) compute_derivatives(x);
  std::fill(grad_f, grad_f + setup_.layout.n, 0.0);
  for_each_piece([&](const auto& d) {
    using P = typename std::remove_reference_t<decltype(d)>::PieceType;
    if (!d.active || !d.objective) return;
    if constexpr (!LinearPiece<P>) {
      for (std::size_t k = 0; k < d.vars.size(); ++k) grad_f[d.vars[k]] += d.grad[k];
    }
  });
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
  if (l.battery_states) {
    for (int i = 0; i < l.nodes; ++i) {
      double& gi = g[l.interval_row(i, l.row_battery_state)];
      gi -= x[l.var(i, kSlotEb)];
      if (i + 1 < l.nodes) gi += x[l.var(i + 1, kSlotEb)];
    }
  }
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
        if constexpr (LinearPiece<P>) {
          values[d.jac_dest[i * K + k]] += d.coef[k];
        } else {
          values[d.jac_dest[i * K + k]] += d.grad[i * K + k];
        }
      }
    }
  });
  if (setup_.layout.battery_states) {
    for (int i = 0; i < nodes; ++i) {
      values[battery_jac_dest_[2 * i]] -= 1.0;
      if (i + 1 < nodes) values[battery_jac_dest_[2 * i + 1]] += 1.0;
    }
  }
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
    if constexpr (!LinearPiece<P>) {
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
  using D = Dual2<1>;
  const D mass = D::input(setup_.mass_kg, 0);
  double total = 0.0;
  const int nodes = setup_.layout.nodes;
  for_each_piece([&](const auto& d) {
    using P = typename std::remove_reference_t<decltype(d)>::PieceType;
    if (!d.active) return;
    if constexpr (!LinearPiece<P>) {
      for (int i = 0; i < nodes; ++i) {
        const auto a = gather<P, D>(d.vars, i, x);
        const D r = P::eval(a, setup_.ctx, setup_.geometry[i], mass);
        const double w = d.objective ? obj_factor : lambda[piece_row(d, i)];
        total += w * r.g[0];
      }
    }
  });
  return total;
}

double LapNlp::lap_time(const double* x) const {
  const auto& d = std::get<PieceData<TimePiece>>(pieces_);
  double t = 0.0;
  for (int i = 0; i < setup_.layout.nodes; ++i)
    t += TimePiece::eval(gather<TimePiece, double>(d.vars, i, x), setup_.ctx, setup_.geometry[i],
                         setup_.mass_kg);
  return t;
}

double LapNlp::penalty(const double* x) const {
  const auto& d = std::get<PieceData<PenaltyPiece>>(pieces_);
  if (!d.active) return 0.0;
  double t = 0.0;
  for (int i = 0; i < setup_.layout.nodes; ++i)
    t += PenaltyPiece::eval(gather<PenaltyPiece, double>(d.vars, i, x), setup_.ctx,
                            setup_.geometry[i], setup_.mass_kg);
  return t;
}

}  // namespace pitwall::engine::lap
