// Gradient-enhanced (Sobolev) fit of the nominal map: the synthetic surface's analytic gradient,
// a fit on scattered points that also fits their dT/dΔE_f, dT/dΔE_b, dT/dm, and the branch rules
// of scattered points that carry their own slope.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "engine/map/branches.hpp"
#include "engine/map/nominal_fit.hpp"
#include "engine/map/rng.hpp"
#include "fit_support.hpp"

namespace pitwall::engine {
namespace {

using test::surface;

constexpr double kF = 75e6;  // the surface's nominal fuel energy

// Central differences of the surface in each input, against the analytic gradient, away from
// the kink in ΔE_f and the bound penalties' kinks in ΔE_b (where the one-sided slopes differ).
TEST(SyntheticSurface, GradientMatchesFiniteDifferences) {
  const SyntheticSurface& s = surface();
  FitRng rng(17);
  const Eigen::Vector3d h(1e3, 1e2, 1e-2);
  int lap_checked = 0;
  for (int k = 0; k < 400; ++k) {
    const double x[3] = {rng.uniform(0.8, 1.1) * kF, rng.uniform(-2e6, 2e6), rng.uniform(700, 800)};
    const double e = rng.uniform(0.0, 4e6);
    if (std::abs(x[0] - s.kink_fuel_j(x[1], x[2])) < 1e5) continue;
    const Eigen::Vector3d g = s.nominal_gradient(x[0], x[1], x[2]);
    const Eigen::Vector3d gl = s.lap_gradient({x[0], x[1], x[2], e});
    const bool near_penalty_kink =
        std::abs(x[1]) < 1e3 ||
        (s.lower_penalty_s(x[1], e) > 0.0 &&
         std::abs(s.lower_penalty_s(x[1], e) - s.upper_penalty_s(x[1], e)) < 1e-3) ||
        (s.lower_penalty_s(x[1], e) == 0.0) != (s.lower_penalty_s(x[1] + 1e4, e) == 0.0) ||
        (s.upper_penalty_s(x[1], e) == 0.0) != (s.upper_penalty_s(x[1] + 1e4, e) == 0.0);
    for (int i = 0; i < 3; ++i) {
      double up[3] = {x[0], x[1], x[2]}, down[3] = {x[0], x[1], x[2]};
      up[i] += h(i);
      down[i] -= h(i);
      const double fd =
          (s.nominal_s(up[0], up[1], up[2]) - s.nominal_s(down[0], down[1], down[2])) /
          (2.0 * h(i));
      EXPECT_NEAR(g(i), fd, 1e-6 * std::abs(fd) + 1e-11) << k << " input " << i;
      if (near_penalty_kink) continue;
      const double fl =
          (s.lap_time_s({up[0], up[1], up[2], e}) - s.lap_time_s({down[0], down[1], down[2], e})) /
          (2.0 * h(i));
      EXPECT_NEAR(gl(i), fl, 1e-6 * std::abs(fl) + 1e-11) << k << " input " << i;
    }
    lap_checked += near_penalty_kink ? 0 : 1;
  }
  EXPECT_GT(lap_checked, 300);
  // Asked for, the grid's points carry the gradient, battery-limit points their penalty's too.
  SyntheticGrid grid = test::test_grid(0.0);
  grid.gradients = true;
  int battery = 0;
  for (const MapPoint& p : synthetic_points(s, grid)) {
    ASSERT_TRUE(p.has_gradient);
    const Eigen::Vector3d expected =
        p.nominal ? s.nominal_gradient(p.fuel_j, p.battery_delta_j, p.mass_kg)
                  : s.lap_gradient({p.fuel_j, p.battery_delta_j, p.mass_kg, p.battery_init_j});
    EXPECT_EQ(p.gradient, expected);
    battery += p.nominal ? 0 : 1;
  }
  EXPECT_GT(battery, 0);
  EXPECT_FALSE(synthetic_points(s, test::test_grid(0.0)).front().has_gradient);
}

// `n` nominal points scattered uniformly over the surface's box, each with its exact gradient.
std::vector<MapPoint> scattered(int n, std::uint64_t seed, double noise_s) {
  FitRng rng(seed);
  std::vector<MapPoint> pts;
  for (int i = 0; i < n; ++i) {
    MapPoint p;
    p.fuel_j = rng.uniform(0.82, 1.08) * kF;
    p.battery_delta_j = rng.uniform(-2e6, 2e6);
    p.mass_kg = rng.uniform(700, 800);
    p.lap_time_s = surface().nominal_s(p.fuel_j, p.battery_delta_j, p.mass_kg) +
                   noise_s * (rng.uniform01() + rng.uniform01() + rng.uniform01() - 1.5) * 2.0;
    p.has_gradient = true;
    p.gradient = surface().nominal_gradient(p.fuel_j, p.battery_delta_j, p.mass_kg);
    pts.push_back(p);
  }
  return pts;
}

// Off the grid's lines a point with a gradient is assigned by the sign of its own dT/dΔE_f:
// exact right up to the kink, where a neighbours' plane straddles it (the local-slope rule,
// ScatteredPointsUseTheLocalSlope, gets up to 2 % of the points 3 % of nominal fuel away wrong).
TEST(Branches, ScatteredPointsWithGradientsUseTheirOwnSlope) {
  std::vector<MapPoint> pts = scattered(800, 11, 0.0);
  const BranchAssignment a = assign_branches(pts, BranchOptions{});
  EXPECT_EQ(a.lines, 0u);
  EXPECT_EQ(a.by_slope, pts.size());
  EXPECT_EQ(a.by_gradient, pts.size());
  std::size_t near = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double d = pts[i].fuel_j - surface().kink_fuel_j(pts[i].battery_delta_j, pts[i].mass_kg);
    near += std::abs(d) < 0.03 * kF ? 1 : 0;
    EXPECT_EQ(a.branch[i], d <= 0.0 ? Branch::kFalling : Branch::kRising) << i;
  }
  EXPECT_GT(near, 100u);
  // The point's slope decides even against all its neighbours': a falling point among rising ones.
  pts = scattered(40, 12, 0.0);
  for (MapPoint& p : pts) p.fuel_j = 1.07 * kF;  // all past the kink
  for (MapPoint& p : pts) p.gradient(0) = 1e-6;
  pts[7].gradient(0) = -1e-7;
  const BranchAssignment b = assign_branches(pts, BranchOptions{});
  EXPECT_EQ(b.branch[7], Branch::kFalling);
  EXPECT_EQ(b.branch[8], Branch::kRising);
  // On a grid the lines decide, gradients or not: the same assignment.
  SyntheticGrid g = test::test_grid();
  const BranchAssignment plain = assign_branches(synthetic_points(surface(), g), BranchOptions{});
  g.gradients = true;
  const BranchAssignment with = assign_branches(synthetic_points(surface(), g), BranchOptions{});
  EXPECT_EQ(with.branch, plain.branch);
  EXPECT_EQ(with.far, plain.far);
  EXPECT_EQ(with.by_gradient, 0u);
}

// A scattered rising point more than the cap above its (ΔE_b, m)'s kink lap time, estimated from
// the falling neighbours' gradients, is floored there, not fitted; the floor over-estimates the
// true kink + cap slightly (first-order transport from points just left of the kink).
TEST(Branches, FarRisingScatteredPointsAreFlooredFromTheirNeighboursGradients) {
  std::vector<MapPoint> pts = scattered(300, 13, 0.0);
  MapPoint outlier;
  outlier.fuel_j = 1.08 * kF;  // the surface is 4.3 s above the kink there
  outlier.battery_delta_j = 0.3e6;
  outlier.mass_kg = 741.0;
  outlier.lap_time_s = surface().nominal_s(outlier.fuel_j, 0.3e6, 741.0) + 25.0;
  outlier.has_gradient = true;
  outlier.gradient = surface().nominal_gradient(outlier.fuel_j, 0.3e6, 741.0);
  pts.push_back(outlier);
  BranchOptions o;
  const BranchAssignment a = assign_branches(pts, o);
  const std::size_t last = pts.size() - 1;
  ASSERT_TRUE(is_far(a, last));
  EXPECT_EQ(a.branch[last], Branch::kRising);
  const double kink_s = surface().nominal_s(surface().kink_fuel_j(0.3e6, 741.0), 0.3e6, 741.0);
  EXPECT_GE(a.far_floor_s[last], kink_s + o.far_rising_cap_s - 1e-3);
  EXPECT_LT(a.far_floor_s[last], kink_s + o.far_rising_cap_s + 0.1);
  // Every floored point is rising and more than the cap above its true kink, and every rising
  // point well within the cap (by 0.2 s) is fitted.
  std::size_t far = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const MapPoint& p = pts[i];
    const double k = surface().nominal_s(surface().kink_fuel_j(p.battery_delta_j, p.mass_kg),
                                         p.battery_delta_j, p.mass_kg);
    if (is_far(a, i)) {
      ++far;
      EXPECT_EQ(a.branch[i], Branch::kRising) << i;
      EXPECT_GT(p.lap_time_s, k + o.far_rising_cap_s) << i;
    } else if (i != last && a.branch[i] == Branch::kRising && p.lap_time_s > k + 3.2) {
      ADD_FAILURE() << "point " << i << " at kink + " << p.lap_time_s - k << " s is not floored";
    }
  }
  EXPECT_EQ(far, a.far);
  EXPECT_GT(far, 5u);
  // Fitted: the map is held above the outlier's floor instead of rising 25 s to it.
  std::vector<bool> is_val(pts.size(), false);
  for (std::size_t i = 0; i < pts.size(); i += 4) is_val[i] = true;
  NominalFitOptions fo;
  fo.gradient.weight = 1.0;
  fo.lm.restarts = 1;
  const NominalFit fit = fit_nominal(pts, is_val, fo, 7);
  const Eigen::Vector3d x(outlier.fuel_j, outlier.battery_delta_j, outlier.mass_kg);
  const double t_map = std::max(fit.n1.value(x), fit.n2.value(x));
  EXPECT_GT(t_map, a.far_floor_s[last] - 0.1);
  EXPECT_LT(t_map, outlier.lap_time_s - 15.0);
  // Without gradients no point off the lines is far: nothing to estimate the kink from.
  for (MapPoint& p : pts) p.has_gradient = false;
  EXPECT_EQ(assign_branches(pts, o).far, 0u);
}

// RMSE of max{N1, N2} against the noise-free surface on an independent dense set, where the
// surface is within the far-rising cap of its kink (beyond it the map is only held above a
// floor).
double truth_rmse(const NominalFit& fit, double cap) {
  FitRng rng(99);
  double sq = 0.0;
  int n = 0;
  for (int k = 0; k < 3000; ++k) {
    const double f = rng.uniform(0.83, 1.07) * kF;
    const double b = rng.uniform(-1.9e6, 1.9e6);
    const double m = rng.uniform(705, 795);
    const double t = surface().nominal_s(f, b, m);
    if (t > surface().nominal_s(surface().kink_fuel_j(b, m), b, m) + cap) continue;
    const Eigen::Vector3d x(f, b, m);
    const double e = std::max(fit.n1.value(x), fit.n2.value(x)) - t;
    sq += e * e;
    ++n;
  }
  return std::sqrt(sq / n);
}

struct Trial {
  double rmse = 0.0;
  double seconds = 0.0;
};

Trial fit_scattered(int n, double weight, double noise_s) {
  const std::vector<MapPoint> pts = scattered(n, 5, noise_s);
  std::vector<bool> is_val(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) is_val[i] = i % 4 == 3;
  NominalFitOptions o;
  o.gradient.weight = weight;
  o.gradient.rising_branch = true;  // the synthetic surface's gradients are exact on both
  const auto t0 = std::chrono::steady_clock::now();
  const NominalFit fit = fit_nominal(pts, is_val, o, 2023);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {truth_rmse(fit, o.branches.far_rising_cap_s), s};
}

// The gradients carry three more numbers per lap: on N scattered points the gradient-enhanced
// fit is at least as close to the truth as the value-only fit on 3N points (docs/maps.md,
// "Gradient-enhanced fit").
TEST(GradientFit, FewerPointsWithGradientsMatchMorePointsWithout) {
  const double noise = 0.01;
  const Trial sobolev = fit_scattered(100, 1.0, noise);
  const Trial values = fit_scattered(300, 0.0, noise);
  const Trial same = fit_scattered(100, 0.0, noise);
  std::printf(
      "[ gradient ] truth rmse: 100 points with gradients %.4f s (%.2f s), 300 without %.4f s "
      "(%.2f s), 100 without %.4f s (%.2f s)\n",
      sobolev.rmse, sobolev.seconds, values.rmse, values.seconds, same.rmse, same.seconds);
  EXPECT_LE(sobolev.rmse, values.rmse);
  EXPECT_LT(sobolev.rmse, 0.5 * same.rmse);
}

// The table of docs/maps.md: truth RMSE versus points and gradient weight (run with
// --gtest_also_run_disabled_tests).
TEST(GradientFit, DISABLED_Table) {
  const double noise =
      std::getenv("PITWALL_NOISE") ? std::atof(std::getenv("PITWALL_NOISE")) : 0.01;
  for (const int n : {50, 100, 200, 400, 800}) {
    std::printf("n %4d", n);
    for (const double w : {0.0, 0.1, 0.3, 1.0, 3.0}) {
      const Trial t = fit_scattered(n, w, noise);
      std::printf("  w %.1f: %.4f s (%.1f s)", w, t.rmse, t.seconds);
    }
    std::printf("\n");
  }
  // The compact test grid (13 + 13 ΔE_f x 7 ΔE_b x 5 m, the branches by its lines).
  for (const double w : {0.0, 0.3, 1.0, 3.0}) {
    SyntheticGrid g = test::test_grid(noise);
    g.gradients = true;
    g.battery_init = 2;
    std::vector<MapPoint> pts;
    for (const MapPoint& p : synthetic_points(surface(), g))
      if (p.nominal) pts.push_back(p);
    std::vector<bool> is_val(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) is_val[i] = i % 4 == 3;
    NominalFitOptions o;
    o.gradient.weight = w;
    o.gradient.rising_branch = true;
    const auto t0 = std::chrono::steady_clock::now();
    const NominalFit fit = fit_nominal(pts, is_val, o, 2023);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("grid %zu points w %.1f: %.4f s (%.1f s)\n", pts.size(), w,
                truth_rmse(fit, o.branches.far_rising_cap_s), s);
  }
}

}  // namespace
}  // namespace pitwall::engine
