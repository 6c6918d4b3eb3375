#include "engine/map/nominal_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "engine/map/rng.hpp"
#include "engine/model/error.hpp"

namespace pitwall::engine {

namespace {

std::vector<double> evenly(double lo, double hi, int count) {
  if (count < 2) return {0.5 * (lo + hi)};
  std::vector<double> v;
  for (int k = 0; k < count; ++k)
    v.push_back(lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(count - 1));
  return v;
}

struct BranchSets {
  TrainingSamples train{3};
  TrainingSamples validation{3};
  GradientSamples train_gradients{3};
  GradientSamples validation_gradients{3};
  std::size_t own = 0;        // least-squares points of this branch
  std::size_t own_train = 0;  // of which in the training split
};

// The paper's 20 neurons (101 weights) need a few hundred points. A branch with fewer training
// points (typically the narrow rising branch of a coarse grid) gets fewer neurons, so that
// there are at least min_points_per_weight points per weight; N has H (n + 2) + 1 weights.
// A fitted derivative is one more equation like a lap time: a point with its gradient counts
// as four (GradientOptions).
Eigen::Index capped_hidden(const NominalFitOptions& o, const BranchSets& s,
                           std::vector<std::string>& warnings, const char* name) {
  const std::size_t train_points = s.own_train + s.train_gradients.size();
  const double weights =
      static_cast<double>(train_points) / std::max(o.min_points_per_weight, 1e-9);
  const auto cap = static_cast<Eigen::Index>(std::floor((weights - 1.0) / 5.0));
  const Eigen::Index h = std::min<Eigen::Index>(std::max<Eigen::Index>(cap, 2), o.hidden);
  if (h < o.hidden)
    warnings.push_back(std::string(name) + ": " + std::to_string(s.own_train) + " training points" +
                       (s.train_gradients.size() > 0
                            ? " and " + std::to_string(s.train_gradients.size()) + " derivatives"
                            : std::string()) +
                       ", " + std::to_string(h) + " neurons instead of " +
                       std::to_string(o.hidden));
  return h;
}

// Least squares on the branch's points, an upper-bound hinge on the others'. A far rising
// point (BranchOptions::far_rising_cap_s) is not fitted: it stands for its floor, which N2 is
// held at or above (lower-bound hinge) and N1 at or below, in training whatever the split says:
// a bound held out of training would not be held at all.
// A fitted point with a gradient also fits the network's derivatives in ΔE_f, ΔE_b and m to
// it (GradientOptions), in the same split as its lap time; a hinge says nothing about slopes.
BranchSets branch_samples(const std::vector<MapPoint>& points, const std::vector<bool>& is_val,
                          const BranchAssignment& assignment, bool falling, double hinge_weight,
                          const GradientOptions& gradient) {
  const double gradient_weight = falling || gradient.rising_branch ? gradient.weight : 0.0;
  BranchSets s;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const MapPoint& p = points[i];
    const double x[3] = {p.fuel_j, p.battery_delta_j, p.mass_kg};
    const Branch b = assignment.branch[i];
    const bool own = falling ? on_falling(b) : on_rising(b);
    if (is_far(assignment, i)) {
      TrainingSamples& dst = s.train;
      const double floor_s = assignment.far_floor_s[i];
      if (own) {
        dst.add(x, floor_s, 1.0, SampleKind::kLowerBound);  // like a data point
      } else if (hinge_weight > 0.0) {
        dst.add(x, floor_s, hinge_weight, SampleKind::kUpperBound);
      }
      continue;
    }
    TrainingSamples& dst = is_val[i] ? s.validation : s.train;
    if (own) {
      dst.add(x, p.lap_time_s, 1.0, SampleKind::kEquality);
      // Only where the point's own dT/dΔE_f has its branch's sign (<= 0 falling, >= 0 rising):
      // a line's kink is its fastest lap, which may lie just past the true kink (or a point
      // just before it go to N2), and there the slope is the other branch's, up to 2.5 s per
      // 3 % of fuel on the synthetic surface, which would bend the network across the kink.
      // Such a point's lap time is fitted all the same; a point fitted by both networks (kBoth)
      // has two slopes and fits none.
      const bool slope_fits =
          b != Branch::kBoth && (falling ? p.gradient(0) <= 0.0 : p.gradient(0) >= 0.0);
      if (p.has_gradient && gradient_weight > 0.0 && slope_fits) {
        GradientSamples& g = is_val[i] ? s.validation_gradients : s.train_gradients;
        for (Eigen::Index k = 0; k < 3; ++k) g.add(x, k, p.gradient(k), gradient_weight);
      }
      ++s.own;
      s.own_train += is_val[i] ? 0 : 1;
    } else if (hinge_weight > 0.0) {
      dst.add(x, p.lap_time_s, hinge_weight, SampleKind::kUpperBound);
    }
  }
  return s;
}

// The hinge on the data holds N2 below the falling branch only at training points; a validation
// point left out of a coarse grid leaves a hole where N2 could bulge above N1 and win the max.
// N2 is therefore also held below the fitted N1 at the falling-branch input positions of the
// held-out points and halfway between neighbouring falling points on each line of constant
// (ΔE_b, m). These use N1's value, never the held-out lap times.
void add_virtual_hinges(const std::vector<MapPoint>& points, const std::vector<bool>& is_val,
                        const std::vector<Branch>& branch, const TanhNetwork& n1, double weight,
                        TrainingSamples& dst) {
  auto add = [&](double f, double b, double m) {
    const double x[3] = {f, b, m};
    dst.add(x, n1.value(Eigen::Vector3d(f, b, m)), weight, SampleKind::kUpperBound);
  };
  for (std::size_t i = 0; i < points.size(); ++i)
    if (is_val[i] && branch[i] == Branch::kFalling)
      add(points[i].fuel_j, points[i].battery_delta_j, points[i].mass_kg);
  for (const auto& line : constant_lines(points, 2)) {
    for (std::size_t k = 1; k < line.size(); ++k) {
      const MapPoint& a = points[line[k - 1]];
      const MapPoint& b = points[line[k]];
      if (branch[line[k]] != Branch::kFalling || b.fuel_j == a.fuel_j) continue;
      add(0.5 * (a.fuel_j + b.fuel_j), a.battery_delta_j, a.mass_kg);
    }
  }
}

// Collocation values of one input over [lo, hi]: the data's distinct values when there are at
// most max_values of them (a grid's lines), else max_values evenly spaced ones.
std::vector<double> collocation_values(std::vector<double> data, int max_values) {
  std::sort(data.begin(), data.end());
  data.erase(std::unique(data.begin(), data.end()), data.end());
  if (data.size() <= static_cast<std::size_t>(std::max(max_values, 1))) return data;
  return evenly(data.front(), data.back(), max_values);
}

// The convexity bounds of ConvexityOptions for one branch's network: d2N/dΔE_b^2 >= min at
// (ΔE_f, ΔE_b, m) over the box of the branch's points (all of them: positions, no lap times),
// dense in ΔE_b.
CurvatureSamples convexity_samples(const std::vector<MapPoint>& points,
                                   const std::vector<Branch>& branch, bool falling,
                                   const ConvexityOptions& o) {
  CurvatureSamples s(3, 1);
  if (!(o.weight > 0.0)) return s;
  std::vector<double> fuel, battery, mass;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!(falling ? on_falling(branch[i]) : on_rising(branch[i]))) continue;
    fuel.push_back(points[i].fuel_j);
    battery.push_back(points[i].battery_delta_j);
    mass.push_back(points[i].mass_kg);
  }
  if (battery.empty()) return s;
  const auto [b_lo, b_hi] = std::minmax_element(battery.begin(), battery.end());
  if (!(*b_hi > *b_lo)) return s;  // one ΔE_b: no curvature to shape
  const std::vector<double> bs = evenly(*b_lo, *b_hi, std::max(o.battery_points, 3));
  for (const double f : collocation_values(fuel, o.max_values))
    for (const double m : collocation_values(mass, o.max_values))
      for (const double b : bs) {
        const double x[3] = {f, b, m};
        s.add(x, o.min_curvature_s_per_j2, o.weight);
      }
  return s;
}

}  // namespace

NominalFit fit_nominal(const std::vector<MapPoint>& points, const std::vector<bool>& is_validation,
                       const NominalFitOptions& options, std::uint64_t seed) {
  if (options.hidden < 1) throw InputError("nominal.hidden", "must be at least 1", ">= 1");
  if (is_validation.size() != points.size())
    throw InputError("nominal points", "validation flags must match the points");
  NominalFit fit;
  fit.report.assignment = assign_branches(points, options.branches);
  const auto& branch = fit.report.assignment.branch;

  // Each network is scaled to the box of its own branch's points, so that the Nguyen-Widrow
  // initialisation tiles the region the network has to fit (the rising branch is a narrow slab
  // of the fuel range); outside it the hinge keeps the network below the data.
  auto scaled = [&](bool falling, Eigen::Index hidden) {
    Eigen::VectorXd lo = Eigen::VectorXd::Constant(3, INFINITY);
    Eigen::VectorXd hi = Eigen::VectorXd::Constant(3, -INFINITY);
    double t_lo = INFINITY;
    double t_hi = -INFINITY;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!(falling ? on_falling(branch[i]) : on_rising(branch[i]))) continue;
      const MapPoint& p = points[i];
      const Eigen::Vector3d x(p.fuel_j, p.battery_delta_j, p.mass_kg);
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
      const double t =
          is_far(fit.report.assignment, i) ? fit.report.assignment.far_floor_s[i] : p.lap_time_s;
      t_lo = std::min(t_lo, t);
      t_hi = std::max(t_hi, t);
    }
    TanhNetwork net = make_tanh_network(3, hidden);
    if (std::isfinite(t_lo)) set_scalings(net, lo, hi, t_lo, t_hi);
    return net;
  };
  LmOptions lm = options.lm;
  const BranchSets falling = branch_samples(points, is_validation, fit.report.assignment, true,
                                            options.hinge_weight, options.gradient);
  const BranchSets rising = branch_samples(points, is_validation, fit.report.assignment, false,
                                           options.hinge_weight, options.gradient);
  fit.n1 = scaled(true, capped_hidden(options, falling, fit.report.warnings, "N1"));
  if (falling.own < static_cast<std::size_t>(std::max(options.min_branch_points, 1)))
    throw InputError("nominal points", "too few points on the falling branch to fit N1",
                     ">= " + std::to_string(options.min_branch_points));
  lm.seed = derive_seed(seed, 1);
  fit.report.n1 = train_network(fit.n1, falling.train, falling.validation, lm,
                                convexity_samples(points, branch, true, options.convexity),
                                falling.train_gradients, falling.validation_gradients);
  if (rising.own < static_cast<std::size_t>(options.min_branch_points)) {
    // No rising branch in the data (the grid stops before the kink): T_nom = N1.
    fit.n2 = fit.n1;
    fit.report.n2 = fit.report.n1;
    fit.report.warnings.push_back("fewer than " + std::to_string(options.min_branch_points) +
                                  " points on the rising branch: N2 = N1");
    return fit;
  }
  fit.n2 = scaled(false, capped_hidden(options, rising, fit.report.warnings, "N2"));
  lm.seed = derive_seed(seed, 2);
  TrainingSamples n2_train = rising.train;
  if (options.hinge_weight > 0.0)
    add_virtual_hinges(points, is_validation, branch, fit.n1, options.hinge_weight, n2_train);
  fit.report.n2 = train_network(fit.n2, n2_train, rising.validation, lm,
                                convexity_samples(points, branch, false, options.convexity),
                                rising.train_gradients, rising.validation_gradients);
  return fit;
}

}  // namespace pitwall::engine
