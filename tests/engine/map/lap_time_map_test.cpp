// LapTimeMap evaluation: every piece's gradient and Hessian in all four inputs against finite
// differences, the max structure of (58) and (62), range flags, and the recorded metrics.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/map/lap_time_map.hpp"
#include "engine/map/rng.hpp"
#include "fit_support.hpp"

namespace pitwall::engine {
namespace {

// Relative steps per input: ΔE_f ~ 7e7 J, ΔE_b ~ 1e6 J, m ~ 750 kg, E_b,init ~ 2e6 J.
const Eigen::Vector4d kStep(1e3, 5e2, 5e-3, 5e2);

using Piece = PieceEval (*)(const MapEval&);

void expect_piece_matches_fd(const LapTimeMap& map, const MapInput& in, Piece piece,
                             const char* name) {
  const PieceEval at = piece(evaluate_map(map, in));
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector4d xp = in.vector(), xm = in.vector();
    xp(i) += kStep(i);
    xm(i) -= kStep(i);
    const MapInput ip{xp(0), xp(1), xp(2), xp(3)}, im{xm(0), xm(1), xm(2), xm(3)};
    const PieceEval p = piece(evaluate_map(map, ip));
    const PieceEval m = piece(evaluate_map(map, im));
    const double g_fd = (p.value - m.value) / (2 * kStep(i));
    EXPECT_NEAR(at.gradient(i), g_fd, 1e-5 * std::abs(g_fd) + 1e-12) << name << " d/dx" << i;
    const Eigen::Vector4d h_fd = (p.gradient - m.gradient) / (2 * kStep(i));
    for (int j = 0; j < 4; ++j)
      EXPECT_NEAR(at.hessian(i, j), h_fd(j), 1e-4 * std::abs(h_fd(j)) + 1e-16)
          << name << " d2/dx" << i << "dx" << j;
  }
}

TEST(LapTimeMap, PiecesMatchFiniteDifferencesInAllInputs) {
  const LapTimeMap& map = test::noisy_fit().map;
  FitRng rng(21);
  for (int k = 0; k < 8; ++k) {
    const MapInput in{rng.uniform(0.85, 1.08) * 75e6, rng.uniform(-1.8e6, 1.8e6),
                      rng.uniform(710, 790), rng.uniform(0.2e6, 3.8e6)};
    expect_piece_matches_fd(
        map, in, [](const MapEval& e) { return e.n1; }, "N1");
    expect_piece_matches_fd(
        map, in, [](const MapEval& e) { return e.n2; }, "N2");
    expect_piece_matches_fd(
        map, in, [](const MapEval& e) { return e.lower; }, "lower");
    expect_piece_matches_fd(
        map, in, [](const MapEval& e) { return e.upper; }, "upper");
  }
}

// The network form of ζ_x (ΔE_f, ΔE_b, E_b,init: the map's inputs 0, 1 and 3) carries its
// derivatives into the right rows and columns of the four-input piece.
TEST(LapTimeMap, NetworkFormCorrectionMatchesFiniteDifferences) {
  LapTimeMap map = test::noisy_fit().map;
  map.upper.enabled = true;
  map.upper.kappa_s_per_j = 2e-8;
  map.upper.zeta = make_tanh_network(kZetaNetworkInputs, 4);
  set_scalings(map.upper.zeta, Eigen::Vector3d(60e6, -2e6, 0.0), Eigen::Vector3d(85e6, 2e6, 4e6),
               0.0, 0.3);
  FitRng rng(23);
  Eigen::VectorXd p(map.upper.zeta.parameter_count());
  for (Eigen::Index i = 0; i < p.size(); ++i) p(i) = rng.uniform(-1.0, 1.0);
  map.upper.zeta.set_parameters(p);
  for (int k = 0; k < 8; ++k) {
    const MapInput in{rng.uniform(0.85, 1.08) * 75e6, rng.uniform(-1.8e6, 1.8e6),
                      rng.uniform(710, 790), rng.uniform(0.2e6, 3.8e6)};
    const PieceEval e = evaluate_map(map, in).upper;
    EXPECT_NE(e.gradient(0), 0.0);  // it depends on the fuel allocation,
    EXPECT_EQ(e.gradient(2), 0.0);  // not on the mass
    EXPECT_NEAR(e.value, map.upper.value(in), 1e-12);
    expect_piece_matches_fd(
        map, in, [](const MapEval& m) { return m.upper; }, "upper (network form)");
  }
}

TEST(LapTimeMap, TotalIsTheMaxStructureAndMatchesFiniteDifferences) {
  const LapTimeMap& map = test::noisy_fit().map;
  FitRng rng(22);
  int checked = 0;
  for (int k = 0; k < 200 && checked < 10; ++k) {
    const MapInput in{rng.uniform(0.85, 1.08) * 75e6, rng.uniform(-1.8e6, 1.8e6),
                      rng.uniform(710, 790), rng.uniform(0.0, 4e6)};
    const MapEval e = evaluate_map(map, in);
    const double nominal = std::max(e.n1.value, e.n2.value);
    const double corr = std::max({0.0, e.lower.value, e.upper.value});
    EXPECT_DOUBLE_EQ(e.lap_time_s, nominal + corr);
    EXPECT_DOUBLE_EQ(e.lap_time_s, map_lap_time_s(map, in));
    // Away from the switching surfaces of the max, the total is smooth and its derivatives
    // are those of the active pieces.
    const double gap = std::min({std::abs(e.n1.value - e.n2.value), std::abs(e.lower.value),
                                 std::abs(e.upper.value), std::abs(e.lower.value - e.upper.value)});
    if (gap < 0.05) continue;
    ++checked;
    expect_piece_matches_fd(
        map, in, [](const MapEval& x) { return x.total; }, "total");
  }
  EXPECT_EQ(checked, 10);
}

TEST(LapTimeMap, FlagsInputsOutsideTheFittedRanges) {
  const LapTimeMap& map = test::noisy_fit().map;
  const MapEval inside = evaluate_map(map, {75e6, 0.0, 750.0, 2e6});
  EXPECT_TRUE(inside.in_range);
  const MapEval outside = evaluate_map(map, {90e6, 0.0, 650.0, 2e6});
  EXPECT_FALSE(outside.in_range);
  ASSERT_EQ(outside.out_of_range.size(), 2u);
  EXPECT_EQ(outside.out_of_range[0], "fuel_j");
  EXPECT_EQ(outside.out_of_range[1], "mass_kg");
  EXPECT_TRUE(std::isfinite(outside.lap_time_s));  // evaluated anyway: the caller decides
  EXPECT_DOUBLE_EQ(map.ranges.fuel_j.max, 1.10 * 75e6);
  EXPECT_DOUBLE_EQ(map.ranges.battery_init_j.max, 4e6);
}

TEST(LapTimeMap, RecordedMetricsReproduceOnTheStoredPoints) {
  const MapFit& fit = test::noisy_fit();
  const auto split = map_validation_split(test::noisy_points(), 0.25, MapFitOptions{}.seed);
  const MapMetrics m = map_metrics(fit.map, test::noisy_points(), split);
  EXPECT_DOUBLE_EQ(m.rmse_nominal_s, fit.map.metrics.rmse_nominal_s);
  EXPECT_DOUBLE_EQ(m.rmse_full_s, fit.map.metrics.rmse_full_s);
  const MapPointCounts& c = fit.map.counts;
  EXPECT_EQ(c.nominal_train + c.nominal_validation, c.nominal_total);
  EXPECT_EQ(c.nominal_validation,
            static_cast<std::size_t>(std::llround(0.25 * static_cast<double>(c.nominal_total))));
  EXPECT_EQ(c.battery_validation,
            static_cast<std::size_t>(std::llround(0.25 * static_cast<double>(c.battery_total))));
  // The full map is well within the map's goal (0.2 s, docs/maps.md) on this synthetic data. (The
  // conservative fraction is counted on a dozen noisy validation points here; the
  // conservativeness itself is tested against the true penalty in battery_fit_test.cpp.)
  EXPECT_LT(fit.map.metrics.rmse_full_s, 0.03);
  EXPECT_GT(fit.map.metrics.battery_conservative_fraction, 0.5);
  std::printf("[ metrics  ] rmse_nominal_s %.4f rmse_battery_s %.4f rmse_full_s %.4f max %.4f\n",
              m.rmse_nominal_s, m.rmse_battery_s, m.rmse_full_s, m.max_abs_full_s);
}

}  // namespace
}  // namespace pitwall::engine
