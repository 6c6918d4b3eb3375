// Nominal map (58): branch assignment and the two-network fit on the synthetic surface.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/map/branches.hpp"
#include "engine/map/curvature.hpp"
#include "engine/map/map_fit.hpp"
#include "engine/map/rng.hpp"
#include "engine/model/error.hpp"
#include "fit_support.hpp"

namespace pitwall::engine {
namespace {

using test::surface;

std::vector<MapPoint> nominal_only(const std::vector<MapPoint>& pts) {
  std::vector<MapPoint> out;
  for (const MapPoint& p : pts)
    if (p.nominal) out.push_back(p);
  return out;
}

TEST(Branches, GridLinesSplitAtTheKink) {
  const SyntheticGrid g = test::test_grid(0.0);
  const auto pts = nominal_only(synthetic_points(surface(), g));
  const BranchAssignment a = assign_branches(pts, BranchOptions{});
  EXPECT_EQ(a.lines, static_cast<std::size_t>(g.battery_delta * g.mass));
  EXPECT_EQ(a.on_lines, pts.size());
  EXPECT_EQ(a.by_slope, 0u);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    // Without noise the kink point is the grid point next to the true kink: every point of the
    // line is on the side of the true kink its branch says, give or take that one point.
    const double k = surface().kink_fuel_j(pts[i].battery_delta_j, pts[i].mass_kg);
    const double spacing = 0.0125 * surface().nominal_fuel_j;
    if (pts[i].fuel_j < k - spacing) {
      EXPECT_EQ(a.branch[i], Branch::kFalling) << i;
    }
    if (pts[i].fuel_j > k + spacing) {
      EXPECT_EQ(a.branch[i], Branch::kRising) << i;
    }
  }
}

TEST(Branches, KinkPointGoesToTheFallingBranch) {
  std::vector<MapPoint> line;
  const double t[5] = {93.0, 92.0, 91.5, 92.5, 94.0};
  for (int i = 0; i < 5; ++i) line.push_back({70e6 + 1e6 * i, 0.0, 750.0, 0.0, t[i], true, true});
  const BranchAssignment a = assign_branches(line, BranchOptions{});
  ASSERT_EQ(a.lines, 1u);
  EXPECT_EQ(a.branch[1], Branch::kFalling);
  EXPECT_EQ(a.branch[2], Branch::kFalling);  // the minimum: N1, with N2 held below it
  EXPECT_EQ(a.branch[3], Branch::kRising);
}

TEST(Branches, ScatteredPointsUseTheLocalSlope) {
  FitRng rng(11);
  std::vector<MapPoint> pts;
  for (int i = 0; i < 800; ++i) {
    MapPoint p;
    p.fuel_j = rng.uniform(0.8, 1.10) * surface().nominal_fuel_j;
    p.battery_delta_j = rng.uniform(-2e6, 2e6);
    p.mass_kg = rng.uniform(700, 800);
    p.lap_time_s = surface().nominal_s(p.fuel_j, p.battery_delta_j, p.mass_kg);
    pts.push_back(p);
  }
  const BranchAssignment a = assign_branches(pts, BranchOptions{});
  EXPECT_EQ(a.lines, 0u);
  EXPECT_EQ(a.by_slope, pts.size());
  std::size_t checked = 0, wrong = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double d = pts[i].fuel_j - surface().kink_fuel_j(pts[i].battery_delta_j, pts[i].mass_kg);
    if (std::abs(d) < 0.03 * surface().nominal_fuel_j) continue;  // near the kink: either
    ++checked;
    wrong += (d < 0) != (a.branch[i] == Branch::kFalling);
  }
  EXPECT_GT(checked, 500u);
  EXPECT_LE(wrong, checked / 50);  // a local plane can straddle the kink
}

TEST(NominalFit, RecoversSurfaceNearTheNoiseLevel) {
  const double noise = test::test_grid().noise_s;
  const MapFit& fit = test::noisy_fit();
  const MapMetrics& m = fit.map.metrics;
  // Validation RMSE includes the noise itself: sqrt(noise^2 + fit error^2). On this coarse grid
  // the fit error is largest at the kinks, between the last point of one branch and the first
  // of the other.
  EXPECT_LT(m.rmse_nominal_s, 2.5 * noise);
  EXPECT_LT(m.train_rmse_nominal_s, 2.0 * noise);
  // Against the noise-free truth on random interior points: the fit averages the noise out.
  FitRng rng(3);
  double sq = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double f = rng.uniform(0.81, 1.09) * surface().nominal_fuel_j;
    const double b = rng.uniform(-1.9e6, 1.9e6);
    const double mass = rng.uniform(705, 795);
    const double e = nominal_lap_time_s(fit.map, f, b, mass) - surface().nominal_s(f, b, mass);
    sq += e * e;
  }
  EXPECT_LT(std::sqrt(sq / n), 2.0 * noise);
  std::printf("[ metrics  ] rmse_nominal_s %.4f train %.4f vs truth %.4f\n", m.rmse_nominal_s,
              m.train_rmse_nominal_s, std::sqrt(sq / n));
}

TEST(NominalFit, LargeGridRecoversTheNoiseLevel) {
  // Denser in battery energy and mass: the validation RMSE comes down to the noise.
  SyntheticGrid g = test::test_grid();
  g.battery_delta = 9;
  g.mass = 7;
  g.battery_init = 2;  // (battery data not needed here)
  const MapFit fit = fit_lap_time_map(synthetic_points(surface(), g), MapFitOptions{});
  EXPECT_LT(fit.map.metrics.rmse_nominal_s, 1.5 * g.noise_s);
  std::printf("[ metrics  ] rmse_nominal_s %.4f on %zu points\n", fit.map.metrics.rmse_nominal_s,
              fit.map.counts.nominal_total);
}

TEST(NominalFit, WithoutTheHingeTheMaxPicksTheWrongBranch) {
  // The one-sided hinge is what makes max{N1, N2} follow the data: without it each network
  // extrapolates freely across the kink and the max is far off.
  MapFitOptions o;
  o.nominal.hinge_weight = 0.0;
  std::vector<MapPoint> nominal = nominal_only(test::noisy_points());
  const MapFit fit = fit_lap_time_map(nominal, o);
  EXPECT_GT(fit.map.metrics.rmse_nominal_s, 5.0 * test::noisy_fit().map.metrics.rmse_nominal_s);
}

// The lap time is convex in ΔE_b (the surface's 0.02 b^2: +0.04 s/MJ^2) and the race plan follows
// the sign of T_nom's curvature in it. On data 0.67 MJ apart in ΔE_b, with noise, the fit
// without the convexity bounds bends the wrong way between the data; with them (the default)
// d2T_nom/dΔE_b^2 >= 0 up to a little slack of the soft bounds, at the same accuracy.
TEST(NominalFit, ConvexityBoundsKeepTNomConvexInTheBatteryCharge) {
  BatteryCurvatureOptions co;
  co.fuel_lo_j = 0.85 * surface().nominal_fuel_j;
  co.fuel_hi_j = 1.05 * surface().nominal_fuel_j;
  const MapFit& plain = test::noisy_fit();  // the default: no convexity bounds
  ASSERT_EQ(MapFitOptions{}.nominal.convexity.weight, 0.0);
  MapFitOptions on;
  on.nominal.convexity.weight = 1.0;
  const MapFit shaped = fit_lap_time_map(test::noisy_points(), on);
  const auto c_shaped = battery_curvature(shaped.map, test::noisy_points(), co);
  const auto c_plain = battery_curvature(plain.map, test::noisy_points(), co);
  std::printf(
      "[ curvature] min d2T/dΔE_b^2: plain %.4f s/MJ^2 (%zu of %zu < 0), shaped %.4f "
      "(%zu < 0); rmse_nominal %.4f / %.4f s\n",
      1e12 * c_plain.min_s_per_j2, c_plain.negative, c_plain.samples, 1e12 * c_shaped.min_s_per_j2,
      c_shaped.negative, plain.map.metrics.rmse_nominal_s, shaped.map.metrics.rmse_nominal_s);
  EXPECT_GT(c_shaped.lines, 20u);
  EXPECT_LT(c_plain.min_s_per_j2, -0.02e-12);
  EXPECT_GT(c_shaped.min_s_per_j2, -0.005e-12);
  EXPECT_LT(shaped.map.metrics.rmse_nominal_s, 1.1 * plain.map.metrics.rmse_nominal_s);
}

TEST(NominalFit, FitIsDeterministic) {
  const MapFit again = fit_lap_time_map(test::noisy_points(), MapFitOptions{});
  const MapFit& first = test::noisy_fit();
  EXPECT_EQ(again.map.n1.parameters(), first.map.n1.parameters());
  EXPECT_EQ(again.map.n2.parameters(), first.map.n2.parameters());
  EXPECT_EQ(again.map.lower.zeta.parameters(), first.map.lower.zeta.parameters());
  EXPECT_EQ(again.map.upper.kappa_s_per_j, first.map.upper.kappa_s_per_j);
  EXPECT_EQ(again.map.metrics.rmse_full_s, first.map.metrics.rmse_full_s);
}

TEST(NominalFit, RejectsBadPointsByName) {
  std::vector<MapPoint> pts = nominal_only(test::noisy_points());
  pts[7].lap_time_s = NAN;
  try {
    fit_lap_time_map(pts, MapFitOptions{});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.problems().front().field, "points[7].lap_time_s");
  }
  pts[7].ok = false;  // a failed solve is excluded, not an error
  const MapFit fit = fit_lap_time_map(pts, MapFitOptions{});
  EXPECT_EQ(fit.map.counts.excluded, 1u);
}

}  // namespace
}  // namespace pitwall::engine
