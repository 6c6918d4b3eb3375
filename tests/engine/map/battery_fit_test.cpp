// Battery-limit correction (59)-(62): signs of the slopes, conservativeness against the known
// penalty, noise rejection and disabled corrections.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/map/battery_fit.hpp"
#include "engine/map/rng.hpp"
#include "engine/model/error.hpp"
#include "fit_support.hpp"

namespace pitwall::engine {
namespace {

using test::surface;

double true_penalty(double db, double e) {
  return std::max(surface().lower_penalty_s(db, e), surface().upper_penalty_s(db, e));
}

TEST(BatteryFit, SlopesHaveThePhysicalSigns) {
  const LapTimeMap& map = test::noisy_fit().map;
  ASSERT_TRUE(map.lower.enabled);
  ASSERT_TRUE(map.upper.enabled);
  EXPECT_LT(map.lower.kappa_s_per_j, 0.0);  // lower bound bites at low initial energy
  EXPECT_GT(map.upper.kappa_s_per_j, 0.0);  // upper bound at high initial energy
  EXPECT_GE(map.counts.battery_affected_lower, 5u);
  EXPECT_GE(map.counts.battery_affected_upper, 10u);
}

TEST(BatteryFit, CorrectionIsConservative) {
  // Over the feasible (ΔE_b, E_b,init) range of the data, wherever the true penalty is clearly
  // present the fitted correction does not underestimate it (beyond two noise levels), and on
  // average it overestimates: the map errs towards keeping away from the bounds.
  const LapTimeMap& map = test::noisy_fit().map;
  const double noise = test::test_grid().noise_s;
  FitRng rng(5);
  int affected = 0, under = 0;
  double bias = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const double db = rng.uniform(-2e6, 2e6);
    const double e = rng.uniform(0.0, 4e6);
    if (!surface().feasible(db, e)) continue;
    const double truth = true_penalty(db, e);
    if (truth < 0.05) continue;
    const MapInput at{75e6, db, 750.0, e};
    const double fit = std::max({0.0, map.lower.value(at), map.upper.value(at)});
    ++affected;
    under += fit < truth - 2.0 * noise;
    bias += fit - truth;
  }
  ASSERT_GT(affected, 1000);
  EXPECT_LE(under, affected / 20) << "underestimated at " << under << " of " << affected;
  EXPECT_GT(bias / affected, 0.0);
  std::printf("[ metrics  ] affected %d underestimated %d mean overestimate %.4f s\n", affected,
              under, bias / affected);
}

TEST(BatteryFit, InactiveWhereTheBoundsDoNotBite) {
  // In the middle of the battery window neither bound is hit: the correction must be 0 there.
  const LapTimeMap& map = test::noisy_fit().map;
  for (double db : {-1e6, 0.0, 1e6})
    for (double e = 1.6e6; e <= 2.4e6; e += 0.1e6) {
      if (true_penalty(db, e) > 0.0) continue;
      EXPECT_LE(map.lower.value({75e6, db, 750.0, e}), 0.0) << db << " " << e;
      EXPECT_LE(map.upper.value({75e6, db, 750.0, e}), 1e-3) << db << " " << e;
    }
}

TEST(BatteryFit, IsolatedNoisyResidualIsIgnored) {
  // One slice, residuals 0 except a clear upper-bound hit at the top and one large noisy value
  // in the middle: the noise must not flatten the slope.
  std::vector<MapPoint> pts;
  std::vector<double> r;
  for (int k = 0; k <= 10; ++k) {
    const double e = 0.4e6 * k;
    pts.push_back({75e6, 0.0, 750.0, e, 90.0, false, true});
    r.push_back(e > 3.3e6 ? 0.3 * (e - 3.3e6) / 1e6 : 0.0);
  }
  r[5] = 0.08;  // noise at E = 2 MJ
  // Two more slices so that a slope is shared.
  for (double db : {-1e6, 1e6})
    for (int k = 0; k <= 10; ++k) {
      const double e = 0.4e6 * k;
      pts.push_back({75e6, db, 750.0, e, 90.0, false, true});
      r.push_back(e > 3.3e6 ? 0.3 * (e - 3.3e6) / 1e6 : 0.0);
    }
  BatteryFitOptions paper;
  paper.zeta_form = BatteryZetaForm::kPaper;
  const BatteryFit fit = fit_battery_correction(pts, r, 0.02, paper, 1);
  EXPECT_EQ(fit.report.ignored, 1u);
  EXPECT_FALSE(fit.lower.enabled);
  ASSERT_TRUE(fit.upper.enabled);
  EXPECT_NEAR(fit.upper.kappa_s_per_j * 1e6, 0.3, 0.05);
}

TEST(BatteryFit, NoBatteryDataDisablesBothCorrections) {
  std::vector<MapPoint> nominal;
  for (const MapPoint& p : test::noisy_points())
    if (p.nominal) nominal.push_back(p);
  const MapFit fit = fit_lap_time_map(nominal, MapFitOptions{});
  EXPECT_FALSE(fit.map.lower.enabled);
  EXPECT_FALSE(fit.map.upper.enabled);
  const MapEval e = evaluate_map(fit.map, {75e6, 0.0, 750.0, 2e6});
  EXPECT_EQ(e.battery_correction_s, 0.0);
  EXPECT_EQ(e.lower.value, kDisabledCorrection_s);
  EXPECT_FALSE(fit.report.warnings.empty());
}

// Battery lines solved exactly (as a map build's lines are: their plateau is the line's nominal
// lap) are measured against their plateau, not against T_nom: the plain minimum effect
// (affected_min_s) decides what is affected instead of 3 training RMSEs of T_nom, so effects
// of 0.02-0.03 s still count; noisy lines (no plateau) keep the T_nom residual and its wider
// threshold.
TEST(BatteryFit, ExactLinesAreMeasuredAgainstTheirPlateau) {
  std::vector<MapPoint> exact = test::noisy_points();
  for (MapPoint& p : exact)
    if (!p.nominal)
      p.lap_time_s =
          surface().lap_time_s({p.fuel_j, p.battery_delta_j, p.mass_kg, p.battery_init_j});
  const MapFitOptions options;
  const MapFit on_plateaus = fit_lap_time_map(exact, options);
  const LapTimeMap& noisy = test::noisy_fit().map;
  ASSERT_GT(noisy.metrics.affected_threshold_s, 1.2 * options.battery.affected_min_s);

  // Every training point the bounds slow by clearly more than the threshold is affected.
  const std::vector<bool> is_val =
      map_validation_split(exact, options.validation_fraction, options.seed);
  std::size_t clear = 0;
  for (std::size_t i = 0; i < exact.size(); ++i) {
    const MapPoint& p = exact[i];
    if (p.nominal || is_val[i] || !p.ok) continue;
    if (true_penalty(p.battery_delta_j, p.battery_init_j) > 1.5 * options.battery.affected_min_s)
      ++clear;
  }
  ASSERT_GT(clear, 10u);
  EXPECT_GE(on_plateaus.map.counts.battery_affected_lower +
                on_plateaus.map.counts.battery_affected_upper + on_plateaus.report.battery.ignored,
            clear);
  EXPECT_GT(
      on_plateaus.map.counts.battery_affected_lower + on_plateaus.map.counts.battery_affected_upper,
      noisy.counts.battery_affected_lower + noisy.counts.battery_affected_upper);
}

// Under the 2026 rules a full store at the start costs a lap more the more fuel it burns, and
// the cost grows quadratically past an onset (the shipped f1-2026 map's data: 67, 275 and 538 ms
// at 48, 55 and 62 MJ with the store full and ΔE_b = 0). The paper's ζ_x(ΔE_b) with a slope
// linear in E_b,init cannot follow that; the network form ζ_x(ΔE_f, ΔE_b, E_b,init) does.
TEST(BatteryFit, NetworkFormFollowsAFuelDependentPenaltyThePaperFormCannot) {
  std::vector<MapPoint> pts;
  std::vector<double> r;
  for (double f : {48e6, 55e6, 62e6})
    for (double db = -2e6; db <= 2e6; db += 1e6)
      for (double e = 0.0; e <= 4e6 + 1.0; e += 0.25e6) {
        if (e + db < 0.0 || e + db > 4e6) continue;
        const double onset = 2e6 - 0.5 * db;
        const double a = 0.02 + 0.05 * (f - 48e6) / 14e6;  // s/MJ^2
        const double over = std::max(0.0, e - onset) / 1e6;
        pts.push_back({f, db, 800.0, e, 100.0, false, true});
        r.push_back(a * over * over);
      }
  const auto rmse = [&](const BatteryFit& fit) {
    double sq = 0.0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const MapInput in{pts[i].fuel_j, pts[i].battery_delta_j, pts[i].mass_kg,
                        pts[i].battery_init_j};
      const double c = std::max({0.0, fit.lower.value(in), fit.upper.value(in)});
      sq += (c - r[i]) * (c - r[i]);
    }
    return std::sqrt(sq / static_cast<double>(pts.size()));
  };
  BatteryFitOptions paper;
  paper.zeta_form = BatteryZetaForm::kPaper;
  BatteryFitOptions network;
  network.zeta_form = BatteryZetaForm::kNetwork;
  const BatteryFit a = fit_battery_correction(pts, r, 0.005, paper, 1);
  const BatteryFit b = fit_battery_correction(pts, r, 0.005, network, 1);
  ASSERT_TRUE(b.upper.enabled);
  EXPECT_EQ(b.upper.zeta.inputs(), kZetaNetworkInputs);
  EXPECT_EQ(a.upper.zeta.inputs(), kZetaPaperInputs);
  EXPECT_EQ(b.report.zeta_form, BatteryZetaForm::kNetwork);
  const double rmse_paper = rmse(a);
  const double rmse_network = rmse(b);
  std::printf("[ metrics  ] RMSE paper form %.4f s, network form %.4f s\n", rmse_paper,
              rmse_network);
  EXPECT_GT(rmse_paper, 0.02);
  EXPECT_LT(rmse_network, 0.01);
  // The auto form needs a validation split, which the map fit has: fit_battery_correction
  // refuses it rather than guess.
  BatteryFitOptions automatic;
  automatic.zeta_form = BatteryZetaForm::kAuto;
  EXPECT_THROW(fit_battery_correction(pts, r, 0.005, automatic, 1), InputError);
}

// A pit grid has its battery-limit points at one ΔE_f: the network form then cannot know how the
// cost changes with ΔE_f and must not invent it (a unit input scale made a lap 3 kJ off that
// ΔE_f cost 0.8 s more).
TEST(BatteryFit, NetworkFormIsConstantInAnInputTheDataHoldFixed) {
  std::vector<MapPoint> pts;
  std::vector<double> r;
  for (double db = -2e6; db <= 2e6; db += 1e6)
    for (double e = 0.0; e <= 4e6 + 1.0; e += 0.25e6) {
      if (e + db < 0.0 || e + db > 4e6) continue;
      const double over = std::max(0.0, 1e6 - e) / 1e6;
      pts.push_back({55.26e6, db, 805.0, e, 110.0, false, true});
      r.push_back(0.3 * over * over);
    }
  BatteryFitOptions network;
  network.zeta_form = BatteryZetaForm::kNetwork;
  const BatteryFit fit = fit_battery_correction(pts, r, 0.005, network, 1);
  ASSERT_TRUE(fit.lower.enabled);
  for (double db : {-1e6, 0.0, 1e6})
    for (double e : {0.25e6, 2e6}) {
      const double at = fit.lower.value({55.26e6, db, 805.0, e});
      for (double f : {36e6, 55.263e6, 76e6})
        EXPECT_NEAR(fit.lower.value({f, db, 805.0, e}), at, 1e-9) << f << " " << db << " " << e;
    }
  EXPECT_LE(fit.lower.value({55.263e6, 0.0, 805.0, 2e6}), 0.005);
}

// Under auto the map fit keeps the form that predicts the battery-limit validation points
// better, and records both scores.
TEST(BatteryFit, AutoKeepsTheFormWithTheLowerValidationRmse) {
  const MapFit& fit = test::noisy_fit();
  const BatteryFitReport& r = fit.report.battery;
  ASSERT_TRUE(std::isfinite(r.paper_validation_rmse_s));
  ASSERT_TRUE(std::isfinite(r.network_validation_rmse_s));
  const bool network = r.network_validation_rmse_s < r.paper_validation_rmse_s;
  EXPECT_EQ(r.zeta_form, network ? BatteryZetaForm::kNetwork : BatteryZetaForm::kPaper);
  EXPECT_NEAR(fit.map.metrics.rmse_battery_s,
              network ? r.network_validation_rmse_s : r.paper_validation_rmse_s, 1e-12);
  const int inputs = network ? kZetaNetworkInputs : kZetaPaperInputs;
  if (fit.map.upper.enabled) {
    EXPECT_EQ(fit.map.upper.zeta.inputs(), inputs);
  }
  if (fit.map.lower.enabled) {
    EXPECT_EQ(fit.map.lower.zeta.inputs(), inputs);
  }
}

}  // namespace
}  // namespace pitwall::engine
