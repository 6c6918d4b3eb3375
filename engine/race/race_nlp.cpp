#include "engine/race/race_nlp.hpp"

#include <algorithm>
#include <cmath>

#include "engine/race/race_bounds.hpp"

namespace pitwall::engine::race {
namespace {

constexpr double kInf = 2e19;  // beyond Ipopt's nlp_{lower,upper}_bound_inf
// Scale of each map input (MapInput order) from internal units to SI.
constexpr double kInputScale[4] = {kMJ, kMJ, 1.0, kMJ};

int next_state(const NlpSetup& s, int lap, int lap_var, int end_var) {
  return lap + 1 < s.laps ? s.lap_var(lap + 1, lap_var) : s.end_var(end_var);
}

MapInput input_at(const NlpSetup& s, const double* x, int lap) {
  return {x[s.lap_var(lap, kFuel)] * kMJ, x[s.lap_var(lap, kBatteryDelta)] * kMJ,
          x[s.lap_var(lap, kMass)], x[s.lap_var(lap, kBattery)] * kMJ};
}

void set_bounds(NlpSetup& s, int var, double lo, double hi) {
  s.x_l[var] = lo;
  s.x_u[var] = hi;
}

}  // namespace

NlpSetup build_nlp_setup(const RaceProblem& p) {
  NlpSetup s;
  const int n_laps = p.lap_count();
  s.laps = n_laps;
  s.n = 7 * n_laps + 3;
  s.mass_per_mj = kMJ / p.h_lhv_j_per_kg;
  s.x_l.assign(s.n, -kInf);
  s.x_u.assign(s.n, kInf);
  s.layout = make_race_layout(p);
  for (int i = 0; i < n_laps; ++i) {
    s.models.push_back(p.laps[i].model.get());
    // A balance row has 3 nonzeros, an epigraph row 5 (its T and the four map inputs).
    s.nnz_jac += 9 + 5 * (s.nominal_rows(i) + s.correction_rows(i));
    s.nnz_hess += 10;
  }
  s.m = s.layout.rows();
  s.g_l.assign(s.m, 0.0);
  s.g_u.assign(s.m, 0.0);
  fill_row_bounds(family_descriptors(), FamilyContext{&p}, s.layout, s.g_l.data(), s.g_u.data());

  // Bounds.
  for (int i = 0; i < n_laps; ++i) {
    const LapBounds b = lap_bounds(p.laps[i], p.battery_window_j);
    set_bounds(s, s.lap_var(i, kFuel), b.fuel_j.lo / kMJ, b.fuel_j.hi / kMJ);  // (4) + map
    set_bounds(s, s.lap_var(i, kBatteryDelta), b.battery_delta_j.lo / kMJ,
               b.battery_delta_j.hi / kMJ);
    // ΔT_b >= 0 (64); without correction pieces ΔT_b = max{0} = 0.
    set_bounds(s, s.lap_var(i, kCorrection), 0.0, s.correction_rows(i) > 0 ? kInf : 0.0);
    set_bounds(s, s.lap_var(i, kBattery), b.battery_j.lo / kMJ, b.battery_j.hi / kMJ);  // (10)-(11)
    set_bounds(s, s.lap_var(i, kMass), b.mass_kg.lo, b.mass_kg.hi);
  }
  // Initial states (5)/(8)/(13), or the measurements of Problem 3.
  const double e_f0 = p.initial_fuel_used_j / kMJ;
  const double e_b0 = p.initial_battery_or_full_j() / kMJ;
  const double m0 = p.initial_mass_kg();
  set_bounds(s, s.lap_var(0, kFuelUsed), e_f0, e_f0);
  set_bounds(s, s.lap_var(0, kBattery), e_b0, e_b0);
  set_bounds(s, s.lap_var(0, kMass), m0, m0);
  // Terminal conditions (6) with the reserve, and (9)-(11).
  const double cap = (p.fuel_load_kg - p.final_fuel_min_kg) * p.h_lhv_j_per_kg / kMJ;
  set_bounds(s, s.end_var(kEndFuelUsed), -kInf, cap);
  set_bounds(s, s.end_var(kEndBattery), std::max(0.0, p.final_battery_min_j) / kMJ,
             p.battery_window_j / kMJ);

  // Cold start: the remaining fuel and the battery energy down to the final requirement spread
  // evenly over the free laps (the heuristic of eq. 69), clamped to each lap's bounds.
  int free_fuel = 0, free_battery = 0;
  double fixed_fuel = 0.0, fixed_battery = 0.0;
  for (int i = 0; i < n_laps; ++i) {
    if (p.laps[i].fixed_fuel_j)
      fixed_fuel += *p.laps[i].fixed_fuel_j / kMJ;
    else
      ++free_fuel;
    if (p.laps[i].fixed_battery_delta_j)
      fixed_battery += *p.laps[i].fixed_battery_delta_j / kMJ;
    else
      ++free_battery;
  }
  const double fuel_each = free_fuel > 0 ? (cap - e_f0 - fixed_fuel) / free_fuel : 0.0;
  const double battery_each =
      free_battery > 0
          ? (std::max(0.0, p.final_battery_min_j) / kMJ - e_b0 - fixed_battery) / free_battery
          : 0.0;
  s.x0.assign(s.n, 0.0);
  double ef = e_f0, eb = e_b0, m = m0;
  for (int i = 0; i < n_laps; ++i) {
    const int f = s.lap_var(i, kFuel), b = s.lap_var(i, kBatteryDelta);
    s.x0[f] = std::clamp(fuel_each, s.x_l[f], s.x_u[f]);
    s.x0[b] = std::clamp(battery_each, s.x_l[b], s.x_u[b]);
    s.x0[s.lap_var(i, kFuelUsed)] = ef;
    s.x0[s.lap_var(i, kBattery)] = eb;
    s.x0[s.lap_var(i, kMass)] = m;
    LapPieces pc;
    s.models[i]->evaluate(input_at(s, s.x0.data(), i), pc);
    s.x0[s.lap_var(i, kNominal)] = pc.nominal_s();
    s.x0[s.lap_var(i, kCorrection)] = s.correction_rows(i) > 0 ? pc.correction_s() : 0.0;
    ef += s.x0[f];
    eb += s.x0[b];
    m -= s.x0[f] * s.mass_per_mj;
  }
  s.x0[s.end_var(kEndFuelUsed)] = ef;
  s.x0[s.end_var(kEndBattery)] = eb;
  s.x0[s.end_var(kEndMass)] = m;
  return s;
}

namespace {

// The warm start's row multipliers carried to this problem's layout family by family: its laps
// are the blocks of a layout of its own. Rows without a counterpart, and the epigraph rows of a
// lap whose map has other pieces than the warm start's (e.g. a pit stop was announced), start
// from T_nom's unit price shared by the nominal rows (stationarity in T_nom: sum λ = -1) and
// ΔT_b's price 0; the balances' multipliers carry over.
void remap_warm_multipliers(NlpSetup& s, const RaceWarmStart& w) {
  auto epigraph = [](Family f) {
    return f == Family::kNominalEpigraph || f == Family::kCorrectionEpigraph;
  };
  auto start = [](Family f, int, int, int rows) {
    return f == Family::kNominalEpigraph ? -1.0 / rows : 0.0;
  };
  // A lap's multipliers count only if they are as many as its family_rows say.
  auto consistent = [&](int lap) {
    int rows = 0;
    for (int n : w.laps[lap].family_rows) rows += n;
    return static_cast<std::size_t>(rows) == w.laps[lap].lambda.size();
  };
  std::vector<double> values;
  for (int i = 0; i < s.laps; ++i)
    if (consistent(i))
      values.insert(values.end(), w.laps[i].lambda.begin(), w.laps[i].lambda.end());
  RaceLayout::Flags present{};
  RaceLayout::Extents extent{};
  for (const FamilyDescriptor& d : family_descriptors()) {
    present[static_cast<int>(d.family)] = true;
    extent[static_cast<int>(d.family)] = d.extent;
  }
  const RaceLayout from(s.laps, present, extent, [&](Family f, int lap) {
    return consistent(lap) ? w.laps[lap].family_rows[static_cast<int>(f)] : 0;
  });
  s.layout.remap_from(from, values.data(), s.lambda0.data(), start);
  for (int i = 0; i < s.laps; ++i) {
    bool same_map = true;
    for (int f = 0; f < kFamilyCount; ++f)
      same_map = same_map &&
                 from.count(static_cast<Family>(f), i) == s.layout.count(static_cast<Family>(f), i);
    if (same_map) continue;
    for (int f = 0; f < kFamilyCount; ++f) {
      const Family family = static_cast<Family>(f);
      if (!epigraph(family)) continue;
      const int rows = s.layout.count(family, i);
      for (int k = 0; k < rows; ++k)
        s.lambda0[s.layout.row(family, i, k)] = start(family, i, k, rows);
    }
  }
}

void rebalance_warm_start(NlpSetup& s, const RaceWarmStart& w) {
  constexpr double kActive = 1e-8;  // multiplier above which a bound counts as active
  double fuel_free = 0.0, fuel_fixed = 0.0, battery_fixed = 0.0;
  int battery_free = 0;
  for (int i = 0; i < s.laps; ++i) {
    const int f = s.lap_var(i, kFuel), b = s.lap_var(i, kBatteryDelta);
    (s.x_l[f] == s.x_u[f] ? fuel_fixed : fuel_free) += s.x0[f];
    if (s.x_l[b] == s.x_u[b])
      battery_fixed += s.x0[b];
    else
      ++battery_free;
  }
  const double e_f0 = s.x_l[s.lap_var(0, kFuelUsed)];
  const double cap = s.x_u[s.end_var(kEndFuelUsed)];
  const double fuel_end = e_f0 + fuel_free + fuel_fixed;
  if (fuel_free > 0.0 && (fuel_end > cap || w.z_u_end[kEndFuelUsed] > kActive)) {
    const double scale = (cap - e_f0 - fuel_fixed) / fuel_free;
    for (int i = 0; i < s.laps; ++i) {
      const int f = s.lap_var(i, kFuel);
      if (s.x_l[f] != s.x_u[f]) s.x0[f] = std::clamp(s.x0[f] * scale, s.x_l[f], s.x_u[f]);
    }
  }
  double battery_end = s.x_l[s.lap_var(0, kBattery)] + battery_fixed;
  for (int i = 0; i < s.laps; ++i) {
    const int b = s.lap_var(i, kBatteryDelta);
    if (s.x_l[b] != s.x_u[b]) battery_end += s.x0[b];
  }
  const double lo = s.x_l[s.end_var(kEndBattery)], hi = s.x_u[s.end_var(kEndBattery)];
  double shift = 0.0;
  if (battery_end < lo || w.z_l_end[kEndBattery] > kActive) shift = lo - battery_end;
  if (battery_end > hi) shift = hi - battery_end;
  if (battery_free > 0 && shift != 0.0)
    for (int i = 0; i < s.laps; ++i) {
      const int b = s.lap_var(i, kBatteryDelta);
      if (s.x_l[b] != s.x_u[b])
        s.x0[b] = std::clamp(s.x0[b] + shift / battery_free, s.x_l[b], s.x_u[b]);
    }
}

}  // namespace

bool apply_warm_start(NlpSetup& s, const RaceWarmStart& w) {
  if (static_cast<int>(w.laps.size()) != s.laps) return false;
  s.z_l0.assign(s.n, 0.0);
  s.z_u0.assign(s.n, 0.0);
  s.lambda0.assign(s.m, 0.0);
  for (int i = 0; i < s.laps; ++i) {
    for (int v = 0; v < RaceWarmStart::kLapVariables; ++v) {
      const int k = s.lap_var(i, v);
      s.x0[k] = std::clamp(w.laps[i].x[v], s.x_l[k], s.x_u[k]);
      s.z_l0[k] = w.laps[i].z_l[v];
      s.z_u0[k] = w.laps[i].z_u[v];
    }
  }
  remap_warm_multipliers(s, w);
  for (int v = 0; v < RaceWarmStart::kEndVariables; ++v) {
    const int k = s.end_var(v);
    s.x0[k] = std::clamp(w.x_end[v], s.x_l[k], s.x_u[k]);
    s.z_l0[k] = w.z_l_end[v];
    s.z_u0[k] = w.z_u_end[v];
  }
  // The warm start may come from a neighbouring problem (another fuel load, measured states).
  // Where its plan used the whole fuel budget (6) or emptied the battery to the final bound (9)
  // (their multipliers are positive), rescale the free allocations to this problem's budget and
  // bound, so that the start keeps these constraints active instead of violating them.
  rebalance_warm_start(s, w);
  // Then re-propagate the states (3), (7), (12) from this problem's initial states with the warm
  // allocations, so that the start satisfies the dynamics, and lift the epigraph variables to
  // the pieces at the new point (63)-(64). Without this an interior-point method treats the
  // small inconsistency like a cold start.
  double ef = s.x_l[s.lap_var(0, kFuelUsed)], eb = s.x_l[s.lap_var(0, kBattery)];
  double m = s.x_l[s.lap_var(0, kMass)];
  for (int i = 0; i <= s.laps; ++i) {
    const bool end = i == s.laps;
    s.x0[end ? s.end_var(kEndFuelUsed) : s.lap_var(i, kFuelUsed)] = ef;
    s.x0[end ? s.end_var(kEndBattery) : s.lap_var(i, kBattery)] = eb;
    s.x0[end ? s.end_var(kEndMass) : s.lap_var(i, kMass)] = m;
    if (end) break;
    const double f = s.x0[s.lap_var(i, kFuel)];
    ef += f;
    eb += s.x0[s.lap_var(i, kBatteryDelta)];
    m -= f * s.mass_per_mj;
    LapPieces pc;
    s.models[i]->evaluate(input_at(s, s.x0.data(), i), pc);
    double& t_nom = s.x0[s.lap_var(i, kNominal)];
    t_nom = std::max(t_nom, pc.nominal_s());
    if (s.correction_rows(i) > 0) {
      double& t_corr = s.x0[s.lap_var(i, kCorrection)];
      t_corr = std::max(t_corr, pc.correction_s());
    }
  }
  s.warm_start = true;
  return true;
}

RaceNlp::RaceNlp(NlpSetup setup) : s_(std::move(setup)), pieces_(s_.laps) {}

const std::vector<LapPieces>& RaceNlp::pieces_at(const double* x) {
  for (int i = 0; i < s_.laps; ++i) s_.models[i]->evaluate(input_at(s_, x, i), pieces_[i]);
  cached_x_.assign(x, x + s_.n);
  have_pieces_ = true;
  return pieces_;
}

void RaceNlp::update(const double* x, bool new_x) {
  // Keyed on the point itself, not only on new_x: Ipopt's derivative checker evaluates
  // perturbed points without announcing them as new.
  if (new_x || !have_pieces_ || !std::equal(cached_x_.begin(), cached_x_.end(), x)) pieces_at(x);
}

NlpSizes RaceNlp::sizes() const {
  return {s_.n, s_.m, s_.nnz_jac, s_.nnz_hess};
}

void RaceNlp::bounds(double* x_l, double* x_u, double* g_l, double* g_u) const {
  std::copy(s_.x_l.begin(), s_.x_l.end(), x_l);
  std::copy(s_.x_u.begin(), s_.x_u.end(), x_u);
  std::copy(s_.g_l.begin(), s_.g_l.end(), g_l);
  std::copy(s_.g_u.begin(), s_.g_u.end(), g_u);
}

void RaceNlp::starting_point(double* x) const {
  std::copy(s_.x0.begin(), s_.x0.end(), x);
}

bool RaceNlp::starting_bound_multipliers(double* z_l, double* z_u) const {
  if (s_.z_l0.empty()) return false;
  std::copy(s_.z_l0.begin(), s_.z_l0.end(), z_l);
  std::copy(s_.z_u0.begin(), s_.z_u0.end(), z_u);
  return true;
}

bool RaceNlp::starting_row_multipliers(double* lambda) const {
  if (s_.lambda0.empty()) return false;
  std::copy(s_.lambda0.begin(), s_.lambda0.end(), lambda);
  return true;
}

bool RaceNlp::objective(const double* x, bool, double& obj) {
  obj = 0.0;
  for (int i = 0; i < s_.laps; ++i)
    obj += x[s_.lap_var(i, kNominal)] + x[s_.lap_var(i, kCorrection)];
  return true;
}

bool RaceNlp::objective_gradient(const double*, bool, double* grad) {
  std::fill(grad, grad + s_.n, 0.0);
  for (int i = 0; i < s_.laps; ++i) {
    grad[s_.lap_var(i, kNominal)] = 1.0;
    grad[s_.lap_var(i, kCorrection)] = 1.0;
  }
  return true;
}

bool RaceNlp::constraints(const double* x, bool new_x, double* g) {
  update(x, new_x);
  for (int i = 0; i < s_.laps; ++i) {
    const RaceLayout& l = s_.layout;
    g[l.row(Family::kFuelBalance, i)] = x[next_state(s_, i, kFuelUsed, kEndFuelUsed)] -
                                        x[s_.lap_var(i, kFuelUsed)] - x[s_.lap_var(i, kFuel)];
    g[l.row(Family::kBatteryBalance, i)] = x[next_state(s_, i, kBattery, kEndBattery)] -
                                           x[s_.lap_var(i, kBattery)] -
                                           x[s_.lap_var(i, kBatteryDelta)];
    g[l.row(Family::kMassBalance, i)] = x[next_state(s_, i, kMass, kEndMass)] -
                                        x[s_.lap_var(i, kMass)] +
                                        x[s_.lap_var(i, kFuel)] * s_.mass_per_mj;
    const LapPieces& pc = pieces_[i];
    const int nominal = l.row(Family::kNominalEpigraph, i);
    const int correction = l.row(Family::kCorrectionEpigraph, i);
    for (int j = 0; j < s_.nominal_rows(i); ++j)
      g[nominal + j] = x[s_.lap_var(i, kNominal)] - pc.nominal[j].value;
    for (int j = 0; j < s_.correction_rows(i); ++j)
      g[correction + j] = x[s_.lap_var(i, kCorrection)] - pc.correction[j].value;
  }
  return true;
}

void RaceNlp::jacobian_structure(int* iRow, int* jCol) {
  int k = 0;
  for (int i = 0; i < s_.laps; ++i) {
    const RaceLayout& l = s_.layout;
    const int rows[3] = {l.row(Family::kFuelBalance, i), l.row(Family::kBatteryBalance, i),
                         l.row(Family::kMassBalance, i)};
    const int cols[3][3] = {
        {next_state(s_, i, kFuelUsed, kEndFuelUsed), s_.lap_var(i, kFuelUsed),
         s_.lap_var(i, kFuel)},
        {next_state(s_, i, kBattery, kEndBattery), s_.lap_var(i, kBattery),
         s_.lap_var(i, kBatteryDelta)},
        {next_state(s_, i, kMass, kEndMass), s_.lap_var(i, kMass), s_.lap_var(i, kFuel)}};
    for (int d = 0; d < 3; ++d)
      for (int c = 0; c < 3; ++c) {
        iRow[k] = rows[d];
        jCol[k++] = cols[d][c];
      }
    // The epigraph rows, nominal (63) then correction (64): each its T and the map inputs.
    const int nominal = s_.nominal_rows(i), pieces = nominal + s_.correction_rows(i);
    for (int j = 0; j < pieces; ++j) {
      const int rr = j < nominal ? l.row(Family::kNominalEpigraph, i, j)
                                 : l.row(Family::kCorrectionEpigraph, i, j - nominal);
      iRow[k] = rr;
      jCol[k++] = s_.lap_var(i, j < nominal ? kNominal : kCorrection);
      for (int in = 0; in < 4; ++in) {
        iRow[k] = rr;
        jCol[k++] = s_.input_var(i, in);
      }
    }
  }
}

bool RaceNlp::jacobian_values(const double* x, bool new_x, double* values) {
  int k = 0;
  update(x, new_x);
  for (int i = 0; i < s_.laps; ++i) {
    const double dyn[9] = {1.0, -1.0, -1.0, 1.0, -1.0, -1.0, 1.0, -1.0, s_.mass_per_mj};
    for (double v : dyn) values[k++] = v;
    const LapPieces& pc = pieces_[i];
    const int nominal = s_.nominal_rows(i), pieces = nominal + s_.correction_rows(i);
    for (int j = 0; j < pieces; ++j) {
      const PieceEval& e = j < nominal ? pc.nominal[j] : pc.correction[j - nominal];
      values[k++] = 1.0;
      for (int in = 0; in < 4; ++in) values[k++] = -e.gradient(in) * kInputScale[in];
    }
  }
  return true;
}

// The objective is linear; each epigraph row g = T - piece contributes -λ ∇²piece.
void RaceNlp::hessian_structure(int* iRow, int* jCol) {
  int k = 0;
  for (int i = 0; i < s_.laps; ++i)
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b <= a; ++b) {
        const int va = s_.input_var(i, a), vb = s_.input_var(i, b);
        iRow[k] = std::max(va, vb);
        jCol[k++] = std::min(va, vb);
      }
}

bool RaceNlp::hessian_values(const double* x, bool new_x, double, const double* lambda,
                             double* values) {
  int k = 0;
  update(x, new_x);
  for (int i = 0; i < s_.laps; ++i) {
    const LapPieces& pc = pieces_[i];
    const int nominal = s_.layout.row(Family::kNominalEpigraph, i);
    const int correction = s_.layout.row(Family::kCorrectionEpigraph, i);
    Eigen::Matrix4d h = Eigen::Matrix4d::Zero();
    for (int j = 0; j < s_.nominal_rows(i); ++j) h -= lambda[nominal + j] * pc.nominal[j].hessian;
    for (int j = 0; j < s_.correction_rows(i); ++j)
      h -= lambda[correction + j] * pc.correction[j].hessian;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b <= a; ++b) values[k++] = h(a, b) * kInputScale[a] * kInputScale[b];
  }
  return true;
}

}  // namespace pitwall::engine::race
