#include "engine/map/battery_fit.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "engine/map/rng.hpp"
#include "engine/model/error.hpp"

namespace pitwall::engine {

namespace {

// kNone: unaffected; kIgnored: above the threshold but outside both bound regions (noise).
enum class Affect : std::uint8_t { kNone, kLower, kUpper, kIgnored };

// Slice index of each point (step 1).
std::vector<std::size_t> slice_points(const std::vector<MapPoint>& points, int max_slices,
                                      std::size_t& count) {
  double lo = INFINITY;
  double hi = -INFINITY;
  for (const MapPoint& p : points) {
    lo = std::min(lo, p.battery_delta_j);
    hi = std::max(hi, p.battery_delta_j);
  }
  const double width = hi - lo;
  std::map<long long, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const long long key =
        width > 0.0 ? std::llround((points[i].battery_delta_j - lo) / (1e-6 * width)) : 0;
    groups[key].push_back(i);
  }
  std::vector<std::size_t> slice(points.size(), 0);
  if (groups.size() <= static_cast<std::size_t>(std::max(max_slices, 1))) {
    std::size_t j = 0;
    for (const auto& [key, idx] : groups) {
      for (std::size_t i : idx) slice[i] = j;
      ++j;
    }
    count = groups.size();
    return slice;
  }
  // Scattered ΔE_b: equal-count bins in order of ΔE_b.
  std::vector<std::size_t> order(points.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return points[a].battery_delta_j < points[b].battery_delta_j;
  });
  count = static_cast<std::size_t>(max_slices);
  for (std::size_t r = 0; r < order.size(); ++r) slice[order[r]] = r * count / order.size();
  return slice;
}

double median(std::vector<double> v);

// Step 1 for one slice. The lower-bound region is E_b,init <= E_l and the upper one E_b,init >=
// E_u, each chosen as the decision stump that maximises (affected - unaffected) points inside it
// (none when that is not positive). This keeps an isolated noisy residual in the middle of the
// E_b,init range from passing for a bound hit. Should the regions overlap (a slice with only a
// narrow feasible E_b,init range), the affected points are split at the median E_b,init of the
// unaffected ones instead.
void classify_slice(const std::vector<MapPoint>& points, const std::vector<double>& residual_s,
                    const std::vector<double>& threshold_s, std::vector<std::size_t> idx,
                    std::vector<Affect>& affect) {
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
    return points[a].battery_init_j < points[b].battery_init_j;
  });
  const std::size_t n = idx.size();
  auto e = [&](std::size_t k) { return points[idx[k]].battery_init_j; };
  auto hit = [&](std::size_t k) { return residual_s[idx[k]] > threshold_s[idx[k]]; };
  // Upper: region [k, n), k at the start of a group of equal E; the largest region wins ties.
  long best_u = 0;
  std::size_t start_u = n;
  long score = 0;
  for (std::size_t k = n; k-- > 0;) {
    score += hit(k) ? 1 : -1;
    if ((k == 0 || e(k - 1) < e(k)) && score >= best_u && score > 0) {
      best_u = score;
      start_u = k;
    }
  }
  // Lower: region [0, k], k at the end of a group of equal E.
  long best_l = 0;
  std::size_t end_l = SIZE_MAX;  // none
  score = 0;
  for (std::size_t k = 0; k < n; ++k) {
    score += hit(k) ? 1 : -1;
    if ((k + 1 == n || e(k + 1) > e(k)) && score >= best_l && score > 0) {
      best_l = score;
      end_l = k;
    }
  }
  if (end_l != SIZE_MAX && start_u <= end_l) {
    std::vector<double> unaffected_e;
    for (std::size_t k = 0; k < n; ++k)
      if (!hit(k)) unaffected_e.push_back(e(k));
    const double split = unaffected_e.empty() ? 0.5 * (e(0) + e(n - 1)) : median(unaffected_e);
    for (std::size_t k = 0; k < n; ++k)
      if (hit(k)) affect[idx[k]] = e(k) < split ? Affect::kLower : Affect::kUpper;
    return;
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!hit(k)) continue;
    const bool lower = end_l != SIZE_MAX && k <= end_l;
    const bool upper = k >= start_u;
    affect[idx[k]] = lower ? Affect::kLower : upper ? Affect::kUpper : Affect::kIgnored;
  }
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// One term of the loss of step 2: prediction a . θ against target y.
struct Term {
  double e_n = 0.0;        // normalised E_b,init
  std::size_t column = 0;  // offset variable of the term's slice
  double target = 0.0;
  bool affected = false;
};

struct SideProblem {
  std::vector<Term> terms;
  std::size_t offsets = 0;
  double w_over = 1.0;
  double w_under = 10.0;
  double w_unaffected = 1.0;

  double weight(const Term& t, double pred) const {
    if (t.affected) return pred < t.target ? w_under : w_over;
    return pred > 0.0 ? w_unaffected : 0.0;
  }
  double predict(const Term& t, const Eigen::VectorXd& theta) const {
    return theta(0) * t.e_n + theta(1 + static_cast<Eigen::Index>(t.column));
  }
  double objective(const Eigen::VectorXd& theta) const {
    double f = 0.0;
    for (const Term& t : terms) {
      const double p = predict(t, theta);
      const double d = p - (t.affected ? t.target : 0.0);
      f += weight(t, p) * d * d;
    }
    return f;
  }
};

// Damped active-set Newton on the convex piecewise quadratic: on the current active set the
// loss is a weighted least-squares problem; its minimiser is the Newton point, accepted with
// backtracking so that the loss never increases.
Eigen::VectorXd solve_side(const SideProblem& prob, int& iterations) {
  const auto nv = static_cast<Eigen::Index>(prob.offsets + 1);
  auto weighted_ls = [&](const Eigen::VectorXd& at, bool initial) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(nv, nv);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(nv);
    for (const Term& t : prob.terms) {
      double w;
      if (initial) {
        w = t.affected ? prob.w_over : 0.0;
      } else {
        w = prob.weight(t, prob.predict(t, at));
      }
      if (w == 0.0) continue;
      const Eigen::Index c = 1 + static_cast<Eigen::Index>(t.column);
      const double y = t.affected ? t.target : 0.0;
      a(0, 0) += w * t.e_n * t.e_n;
      a(0, c) += w * t.e_n;
      a(c, 0) += w * t.e_n;
      a(c, c) += w;
      b(0) += w * t.e_n * y;
      b(c) += w * y;
    }
    // A tiny ridge keeps the system regular when a slice has a single affected point.
    a.diagonal().array() += 1e-10 * (1.0 + a.diagonal().maxCoeff());
    return Eigen::VectorXd(a.ldlt().solve(b));
  };
  Eigen::VectorXd theta = weighted_ls(Eigen::VectorXd::Zero(nv), true);
  double f = prob.objective(theta);
  iterations = 0;
  for (int it = 0; it < 200; ++it) {
    const Eigen::VectorXd next = weighted_ls(theta, false);
    const Eigen::VectorXd step = next - theta;
    double alpha = 1.0;
    double f_new = prob.objective(next);
    while (f_new > f && alpha > 1e-10) {
      alpha *= 0.5;
      f_new = prob.objective(theta + alpha * step);
    }
    iterations = it + 1;
    if (!(f_new <= f)) break;
    theta += alpha * step;
    const bool done = f - f_new <= 1e-14 * (1.0 + f) || step.norm() <= 1e-12 * (1.0 + theta.norm());
    f = f_new;
    if (done) break;
  }
  return theta;
}

// Far beyond any energy or mass a map covers (J, kg): an input scaled by it is ~0 everywhere.
constexpr double kConstantInputScale = 1e15;

// Steps 3-4 in the network form: ζ_x(ΔE_f, ΔE_b, E_b,init) takes the place of the slices'
// offsets, trained on the points themselves with the loss of step 2: an affected point is a
// target κ E + ζ = r (underestimating it costs underestimate_factor times more), an unaffected
// one bounds the correction from above, κ E + ζ <= 0. Points affected by the other bound, and
// noise (kIgnored), do not take part.
LmReport fit_zeta_network(const std::vector<MapPoint>& points,
                          const std::vector<double>& residual_s, const std::vector<Affect>& affect,
                          Affect kind, BatteryCorrection& corr, const BatteryFitOptions& o,
                          std::uint64_t seed) {
  TrainingSamples zs(kZetaNetworkInputs);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-INFINITY);
  double t_lo = INFINITY;
  double t_hi = -INFINITY;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (affect[i] != kind && affect[i] != Affect::kNone) continue;
    const MapPoint& p = points[i];
    const Eigen::Vector3d x(p.fuel_j, p.battery_delta_j, p.battery_init_j);
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
    const double linear = corr.kappa_s_per_j * p.battery_init_j;
    if (affect[i] == kind) {
      const double t = residual_s[i] - linear;
      zs.add(x.data(), t, o.affected_weight, SampleKind::kEquality);
      if (o.underestimate_factor > 1.0)
        zs.add(x.data(), t, o.affected_weight * (o.underestimate_factor - 1.0),
               SampleKind::kLowerBound);
      t_lo = std::min(t_lo, t);
      t_hi = std::max(t_hi, t);
    } else {
      zs.add(x.data(), -linear, std::max(o.unaffected_weight, 1e-3), SampleKind::kUpperBound);
    }
  }
  corr.zeta = make_tanh_network(kZetaNetworkInputs, o.network_hidden);
  set_scalings(corr.zeta, lo, hi, t_lo, t_hi);
  // An input the data hold at one value (a grid's battery-limit points at one ΔE_f) says
  // nothing about how the cost changes with it: the network is made constant in it, by a scale
  // that maps every value the map covers to ~0, instead of set_scalings' unit scale, which
  // would make a joule off the data's value a whole normalised unit.
  for (Eigen::Index a = 0; a < kZetaNetworkInputs; ++a) {
    if (hi(a) > lo(a)) continue;
    corr.zeta.input_center(a) = lo(a);
    corr.zeta.input_scale(a) = kConstantInputScale;
  }
  LmOptions lm = o.zeta_lm;
  lm.seed = seed;
  return train_network(corr.zeta, zs, TrainingSamples(kZetaNetworkInputs), lm);
}

}  // namespace

const char* battery_zeta_form_name(BatteryZetaForm form) {
  switch (form) {
    case BatteryZetaForm::kPaper:
      return "paper";
    case BatteryZetaForm::kNetwork:
      return "network";
    case BatteryZetaForm::kAuto:
      break;
  }
  return "auto";
}

BatteryFit fit_battery_correction(const std::vector<MapPoint>& points,
                                  const std::vector<double>& residual_s, double threshold_s,
                                  const BatteryFitOptions& o, std::uint64_t seed) {
  return fit_battery_correction(points, residual_s, std::vector<double>(points.size(), threshold_s),
                                o, seed);
}

BatteryFit fit_battery_correction(const std::vector<MapPoint>& points,
                                  const std::vector<double>& residual_s,
                                  const std::vector<double>& thresholds_s,
                                  const BatteryFitOptions& o, std::uint64_t seed) {
  if (residual_s.size() != points.size() || thresholds_s.size() != points.size())
    throw InputError("battery points", "one residual and one threshold per point are required");
  const double threshold_s =
      thresholds_s.empty() ? 0.0 : *std::max_element(thresholds_s.begin(), thresholds_s.end());
  if (o.underestimate_factor < 1.0 || o.affected_weight <= 0.0 || o.unaffected_weight < 0.0)
    throw InputError("battery fit options",
                     "weights must be positive and underestimate_factor >= 1");
  if (o.zeta_form == BatteryZetaForm::kAuto || o.network_hidden < 1)
    throw InputError("battery fit options",
                     "zeta_form must be paper or network (map_fit.cpp chooses for auto) and "
                     "network_hidden >= 1");
  BatteryFit fit;
  fit.report.zeta_form = o.zeta_form;
  fit.report.threshold_s = threshold_s;
  if (points.empty()) {
    fit.report.warnings.push_back("no battery-limit points: corrections disabled");
    return fit;
  }
  std::size_t nslices = 0;
  const std::vector<std::size_t> slice = slice_points(points, o.max_slices, nslices);
  fit.report.slices = nslices;

  // Step 1: which bound affects each point.
  std::vector<Affect> affect(points.size(), Affect::kNone);
  std::vector<std::vector<std::size_t>> members(nslices);
  for (std::size_t i = 0; i < points.size(); ++i) members[slice[i]].push_back(i);
  std::vector<double> slice_db(nslices, 0.0);
  for (std::size_t j = 0; j < nslices; ++j) {
    for (std::size_t i : members[j])
      slice_db[j] += points[i].battery_delta_j / static_cast<double>(members[j].size());
    classify_slice(points, residual_s, thresholds_s, members[j], affect);
  }
  fit.report.ignored =
      static_cast<std::size_t>(std::count(affect.begin(), affect.end(), Affect::kIgnored));

  // Normalised E_b,init for conditioning: κ E + c = κ_n e_n + c with e_n = (E - e_c) / e_s.
  double e_min = INFINITY;
  double e_max = -INFINITY;
  for (const MapPoint& p : points) {
    e_min = std::min(e_min, p.battery_init_j);
    e_max = std::max(e_max, p.battery_init_j);
  }
  const double e_c = 0.5 * (e_min + e_max);
  const double e_s = e_max > e_min ? 0.5 * (e_max - e_min) : 1.0;

  for (int side = 0; side < 2; ++side) {
    const Affect kind = side == 0 ? Affect::kLower : Affect::kUpper;
    BatteryCorrection& corr = side == 0 ? fit.lower : fit.upper;
    BatterySideReport& rep = side == 0 ? fit.report.lower : fit.report.upper;
    const char* name = side == 0 ? "lower" : "upper";
    std::vector<std::size_t> affected_in(nslices, 0);
    for (std::size_t i = 0; i < points.size(); ++i)
      if (affect[i] == kind) ++affected_in[slice[i]];
    rep.affected = std::accumulate(affected_in.begin(), affected_in.end(), std::size_t{0});
    if (rep.affected < static_cast<std::size_t>(std::max(o.min_affected_points, 1))) {
      corr = BatteryCorrection{};
      fit.report.warnings.push_back(std::string(name) + "-bound correction disabled: " +
                                    std::to_string(rep.affected) + " affected points");
      continue;
    }
    // Step 2.
    SideProblem prob;
    prob.w_over = o.affected_weight;
    prob.w_under = o.affected_weight * o.underestimate_factor;
    prob.w_unaffected = o.unaffected_weight;
    std::vector<std::size_t> column(nslices, SIZE_MAX);
    for (std::size_t j = 0; j < nslices; ++j)
      if (affected_in[j] > 0) column[j] = prob.offsets++;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::size_t j = slice[i];
      if (column[j] == SIZE_MAX || (affect[i] != kind && affect[i] != Affect::kNone)) continue;
      prob.terms.push_back(
          {(points[i].battery_init_j - e_c) / e_s, column[j], residual_s[i], affect[i] == kind});
    }
    const Eigen::VectorXd theta = solve_side(prob, rep.newton_iterations);
    corr.enabled = true;
    corr.kappa_s_per_j = theta(0) / e_s;
    if ((side == 0 && corr.kappa_s_per_j >= 0.0) || (side == 1 && corr.kappa_s_per_j <= 0.0))
      fit.report.warnings.push_back(std::string(name) +
                                    "-bound slope kappa has the unexpected sign");
    if (o.zeta_form == BatteryZetaForm::kNetwork) {
      rep.zeta = fit_zeta_network(points, residual_s, affect, kind, corr, o,
                                  derive_seed(seed, 10 + static_cast<std::uint64_t>(side)));
      continue;
    }

    // Steps 3 and 4: ζ_x through the offsets, below the bounds of slices without affected points.
    TrainingSamples zs(1);
    double c_lo = INFINITY;
    double c_hi = -INFINITY;
    double db_lo = INFINITY;
    double db_hi = -INFINITY;
    for (std::size_t j = 0; j < nslices; ++j) {
      BatterySlice s;
      s.battery_delta_j = slice_db[j];
      s.affected = affected_in[j];
      if (column[j] != SIZE_MAX) {
        // Offset in SI: κ_n e_n + c = κ E + (c - κ e_c).
        s.offset_s = theta(1 + static_cast<Eigen::Index>(column[j])) - corr.kappa_s_per_j * e_c;
        zs.add(&s.battery_delta_j, s.offset_s, o.affected_weight, SampleKind::kEquality);
        if (o.underestimate_factor > 1.0)
          zs.add(&s.battery_delta_j, s.offset_s, o.affected_weight * (o.underestimate_factor - 1.0),
                 SampleKind::kLowerBound);
      } else {
        double top = -INFINITY;
        for (std::size_t i : members[j])
          top = std::max(top, corr.kappa_s_per_j * points[i].battery_init_j);
        s.offset_s = -top;
        s.bound_only = true;
        zs.add(&s.battery_delta_j, s.offset_s, std::max(o.unaffected_weight, 1e-3),
               SampleKind::kUpperBound);
      }
      c_lo = std::min(c_lo, s.offset_s);
      c_hi = std::max(c_hi, s.offset_s);
      db_lo = std::min(db_lo, s.battery_delta_j);
      db_hi = std::max(db_hi, s.battery_delta_j);
      rep.slices.push_back(s);
    }
    const auto hidden = static_cast<Eigen::Index>(std::clamp<std::size_t>(
        nslices > 1 ? nslices - 1 : 1, 1, static_cast<std::size_t>(std::max(o.zeta_hidden, 1))));
    corr.zeta = make_tanh_network(1, hidden);
    set_scalings(corr.zeta, Eigen::VectorXd::Constant(1, db_lo),
                 Eigen::VectorXd::Constant(1, db_hi), c_lo, c_hi);
    LmOptions lm = o.zeta_lm;
    lm.seed = derive_seed(seed, 10 + static_cast<std::uint64_t>(side));
    rep.zeta = train_network(corr.zeta, zs, TrainingSamples(1), lm);
  }
  return fit;
}

}  // namespace pitwall::engine
