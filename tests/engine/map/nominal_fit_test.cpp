// Nominal map (58): branch assignment and the two-network fit on the synthetic surface.
#include <gtest/gtest.h>

#include <algorithm>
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

TEST(Branches, FarRisingPointsGetTheirKinkPlusTheCapAsFloor) {
  // A line: slow on the falling branch too (105 s at 70 MJ), kink 98 s at 73 MJ, then +1, +5 and
  // +22 s. With the 3 s cap the last two are far, floored at 101 s; the falling 105 s is not.
  std::vector<MapPoint> line;
  const double t[6] = {105.0, 100.0, 99.0, 98.0, 99.0, 103.0};
  for (int i = 0; i < 6; ++i) line.push_back({70e6 + 1e6 * i, 0.0, 750.0, 0.0, t[i], true, true});
  line.push_back({80e6, 0.0, 750.0, 0.0, 120.0, true, true});
  BranchOptions o;
  ASSERT_EQ(o.far_rising_cap_s, 3.0);
  const BranchAssignment a = assign_branches(line, o);
  EXPECT_EQ(a.far, 2u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_FALSE(is_far(a, i)) << i;
  EXPECT_EQ(a.far_floor_s[5], 101.0);
  EXPECT_EQ(a.far_floor_s[6], 101.0);
  EXPECT_EQ(a.branch[6], Branch::kRising);
  o.far_rising_cap_s = 0.0;  // no cap: every rising point is fitted
  const BranchAssignment none = assign_branches(line, o);
  EXPECT_EQ(none.far, 0u);
  for (std::size_t i = 0; i < line.size(); ++i) EXPECT_FALSE(is_far(none, i)) << i;
}

// A lower bound (a map build's unsolved point beyond the far-rising cap, MapPoint::lower_bound)
// is a floor, never data: it cannot be a line's kink, even when it is the lowest number on the
// line, and it is held at its bound or at the kink + cap, whichever is lower.
TEST(Branches, LowerBoundPointsAreFloorsNeverTheKink) {
  std::vector<MapPoint> line;
  const double t[6] = {105.0, 100.0, 99.0, 98.0, 99.0, 100.5};
  for (int i = 0; i < 6; ++i) line.push_back({70e6 + 1e6 * i, 0.0, 750.0, 0.0, t[i], true, true});
  MapPoint low{77e6, 0.0, 750.0, 0.0, 90.0, true, true};  // a bound below the kink's lap
  low.lower_bound = true;
  MapPoint high{78e6, 0.0, 750.0, 0.0, 104.0, true, true};
  high.lower_bound = true;
  line.push_back(low);
  line.push_back(high);
  BranchOptions o;
  const BranchAssignment a = assign_branches(line, o);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_FALSE(is_far(a, i)) << i;  // kink still 73 MJ
  EXPECT_EQ(a.branch[3], Branch::kFalling);
  EXPECT_EQ(a.far, 2u);
  EXPECT_EQ(a.far_floor_s[6], 90.0);
  EXPECT_EQ(a.far_floor_s[7], 98.0 + o.far_rising_cap_s);
  EXPECT_EQ(a.branch[7], Branch::kRising);
  o.far_rising_cap_s = 0.0;  // no cap: bounds are still floors, at their bound
  const BranchAssignment none = assign_branches(line, o);
  EXPECT_EQ(none.far, 2u);
  EXPECT_EQ(none.far_floor_s[7], 104.0);
  // Off any line (too short to have a kink) a bound is a rising floor at its bound.
  const BranchAssignment alone = assign_branches({high}, BranchOptions{});
  EXPECT_EQ(alone.branch[0], Branch::kRising);
  EXPECT_EQ(alone.far_floor_s[0], 104.0);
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
  // Where the truth is more than the far-rising cap above its kink (this surface rises to 7.5 s)
  // the map is only held above kink + cap, so there it is checked against that floor.
  FitRng rng(3);
  double sq = 0, least_margin = INFINITY;
  int n = 0, floored = 0;
  const double cap = fit.map.fit_options.nominal.branches.far_rising_cap_s;
  for (int i = 0; i < 4000; ++i) {
    const double f = rng.uniform(0.81, 1.09) * surface().nominal_fuel_j;
    const double b = rng.uniform(-1.9e6, 1.9e6);
    const double mass = rng.uniform(705, 795);
    const double t_map = nominal_lap_time_s(fit.map, f, b, mass);
    const double t_kink = surface().nominal_s(surface().kink_fuel_j(b, mass), b, mass);
    if (surface().nominal_s(f, b, mass) > t_kink + cap) {
      least_margin = std::min(least_margin, t_map - (t_kink + cap));
      ++floored;
      continue;
    }
    const double e = t_map - surface().nominal_s(f, b, mass);
    sq += e * e;
    ++n;
  }
  ASSERT_GT(n, 3000);
  EXPECT_LT(std::sqrt(sq / n), 2.0 * noise);
  ASSERT_GT(floored, 0);
  EXPECT_GT(least_margin, -0.1);  // between the grid's far points the floor is not sampled
  std::printf(
      "[ metrics  ] rmse_nominal_s %.4f train %.4f vs truth %.4f (%d points), least "
      "margin over kink + cap %.4f s (%d points)\n",
      m.rmse_nominal_s, m.train_rmse_nominal_s, std::sqrt(sq / n), n, least_margin, floored);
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

// Far up the rising branch the lap solver's minima come in families seconds apart
// (docs/lap-solver.md): some lines' far points sit 10-50 s above their neighbours. Here the
// synthetic data's two highest-fuel values on every other mass are made 25 s slower. Fitted as
// data (no cap) they bend N2 and the kink region with it; with the default cap of 3 s every
// point more than 3 s above its line's kink (those, and the surface's own steepest points, which
// rise to 7.5 s) only holds T_nom at or above kink + 3 s, and the points below the cap, which is
// where races live, fit as well as on clean data.
TEST(NominalFit, FarRisingOutliersAreHeldAboveTheirFloorNotFitted) {
  std::vector<MapPoint> pts = nominal_only(test::noisy_points());
  double top = 0.0, second = 0.0;  // the two highest ΔE_f of the grid
  for (const MapPoint& p : pts) top = std::max(top, p.fuel_j);
  for (const MapPoint& p : pts)
    if (p.fuel_j < top) second = std::max(second, p.fuel_j);
  const BranchAssignment clean = assign_branches(pts, BranchOptions{});
  std::vector<bool> slowed(pts.size(), false);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const bool odd_line = std::lround(pts[i].mass_kg) % 50 != 0;  // masses 700, 725, ... 800
    if (odd_line && pts[i].fuel_j >= second && on_rising(clean.branch[i])) {
      pts[i].lap_time_s += 25.0;
      slowed[i] = true;
    }
  }
  const auto n_slowed = std::count(slowed.begin(), slowed.end(), true);
  ASSERT_GE(n_slowed, 10);
  // The fit's accuracy where it is meant to hold: the points the clean data do not floor.
  auto rms_below_the_cap = [&](const LapTimeMap& map) {
    double sq = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (is_far(clean, i) || slowed[i]) continue;
      const double e =
          nominal_lap_time_s(map, pts[i].fuel_j, pts[i].battery_delta_j, pts[i].mass_kg) -
          pts[i].lap_time_s;
      sq += e * e;
      ++n;
    }
    return std::sqrt(sq / static_cast<double>(n));
  };
  const MapFit capped = fit_lap_time_map(pts, MapFitOptions{});
  MapFitOptions uncapped_options;
  uncapped_options.nominal.branches.far_rising_cap_s = 0.0;
  const MapFit uncapped = fit_lap_time_map(pts, uncapped_options);
  EXPECT_EQ(uncapped.map.counts.nominal_far_rising, 0u);
  const BranchAssignment a = assign_branches(pts, capped.map.fit_options.nominal.branches);
  EXPECT_EQ(capped.map.counts.nominal_far_rising, a.far);
  const double noise = test::test_grid().noise_s;
  const double rms_capped = rms_below_the_cap(capped.map);
  const double rms_uncapped = rms_below_the_cap(uncapped.map);
  const double rms_clean = rms_below_the_cap(test::noisy_fit().map);  // unslowed data, capped
  EXPECT_LT(rms_capped, 1.5 * rms_clean);
  EXPECT_GT(rms_uncapped, 3.0 * rms_capped);
  // Every far point (train and validation): T_nom at or above its floor up to the soft hinge's
  // slack, so the map never makes such a lap look cheap; and the recorded margin is that least.
  double least = INFINITY;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (slowed[i]) {
      EXPECT_TRUE(is_far(a, i)) << i;
    }
    if (!is_far(a, i)) continue;
    least = std::min(least, nominal_lap_time_s(capped.map, pts[i].fuel_j, pts[i].battery_delta_j,
                                               pts[i].mass_kg) -
                                a.far_floor_s[i]);
  }
  EXPECT_GT(least, -5.0 * noise);
  EXPECT_NEAR(capped.map.metrics.far_rising_min_margin_s, least, 1e-9);
  std::printf(
      "[ metrics  ] %ld slowed, %zu far: rms below the cap %.4f capped, %.4f uncapped, "
      "%.4f clean; least margin %.4f s\n",
      static_cast<long>(n_slowed), a.far, rms_capped, rms_uncapped, rms_clean, least);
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
  ASSERT_EQ(MapFitOptions{}.nominal.convexity.weight, 0.0);  // the default: no convexity bounds
  // Both without the far-rising cap: this surface rises up to 7.5 s past its kinks, so the
  // default 3 s cap floors 102 of its (consistent) points, and the convexity bounds over the
  // rising box then cost accuracy (rmse 0.021 vs 0.011 s): the two are not made to work
  // together yet (docs/maps.md, Known gaps); maps use the cap, not the bounds.
  MapFitOptions off;
  off.nominal.branches.far_rising_cap_s = 0.0;
  const MapFit plain = fit_lap_time_map(test::noisy_points(), off);
  MapFitOptions on = off;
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
