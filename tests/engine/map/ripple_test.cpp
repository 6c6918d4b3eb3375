// The ripple check of §V: no local minimum of the fitted T_nom in the flat region (95-105 % of
// the nominal fuel energy) that the data does not have.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/map/ripple.hpp"
#include "engine/model/error.hpp"
#include "fit_support.hpp"

namespace pitwall::engine {
namespace {

RippleCheckOptions window() {
  RippleCheckOptions o;
  o.nominal_fuel_j = test::surface().nominal_fuel_j;
  return o;
}

const MapFit& clean_fit() {
  static const MapFit fit =
      fit_lap_time_map(synthetic_points(test::surface(), test::test_grid(0.0)), MapFitOptions{});
  return fit;
}

TEST(Ripple, TrueSurfaceHasOnlyTheKink) {
  const auto pts = synthetic_points(test::surface(), test::test_grid(0.0));
  const RippleReport r =
      check_ripples([](double f, double b, double m) { return test::surface().nominal_s(f, b, m); },
                    pts, window());
  EXPECT_EQ(r.lines_checked, 35u);
  EXPECT_TRUE(r.ok());
  for (const RippleMinimum& m : r.minima) EXPECT_TRUE(m.explained);  // the kinks
}

TEST(Ripple, DetectsAnArtificialRipple) {
  // The clean fit plus a 50 ms ripple with a 1 % period in ΔE_f, fading out towards 100 %, as a
  // single network produced in the paper: false local minima on the flat falling branch, deeper
  // than the check's 5 ms tolerance where they are in its window.
  const LapTimeMap& map = clean_fit().map;
  const auto pts = synthetic_points(test::surface(), test::test_grid(0.0));
  const double fn = test::surface().nominal_fuel_j;
  const RippleReport r = check_ripples(
      [&](double f, double b, double m) {
        const double fade = std::max(0.0, (fn - f) / (0.05 * fn));
        return nominal_lap_time_s(map, f, b, m) +
               0.05 * fade * std::sin(2 * M_PI * f / (0.01 * fn));
      },
      pts, window());
  EXPECT_FALSE(r.ok());
  EXPECT_GE(r.unexplained, r.lines_checked / 2);  // on most lines
  for (const RippleMinimum& m : r.minima) {
    if (!m.explained) {
      EXPECT_LE(m.fuel_j, fn);    // where the ripple is ...
      EXPECT_LT(m.depth_s, 0.1);  // ... and as deep as it is, not the kink
    }
  }
}

TEST(Ripple, FittedMapHasNoFalseMinima) {
  const auto pts = synthetic_points(test::surface(), test::test_grid(0.0));
  const RippleReport r = check_ripples(clean_fit().map, pts, window());
  EXPECT_EQ(r.lines_checked, 35u);
  EXPECT_TRUE(r.ok()) << r.unexplained << " false minima, e.g. at ΔE_f "
                      << (r.minima.empty() ? 0.0 : r.minima.front().fuel_j);
}

TEST(Ripple, NoisyFitPassesAgainstItsData) {
  const RippleReport r = check_ripples(test::noisy_fit().map, test::noisy_points(), window());
  EXPECT_TRUE(r.ok()) << r.unexplained;
}

TEST(Ripple, NeedsTheNominalFuelEnergy) {
  EXPECT_THROW(check_ripples(clean_fit().map, test::noisy_points(), RippleCheckOptions{}),
               InputError);
}

}  // namespace
}  // namespace pitwall::engine
