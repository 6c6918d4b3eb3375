// Step 1 of the car fit (envelope_fit.hpp): force points from Newton's second law, and each
// half-axis fitted as the upper envelope of its points by speed band, so that fewer outliers per
// band than envelope_rank cannot lift it.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "engine/ident/envelope_fit.hpp"
#include "engine/model/physics.hpp"
#include "tests/engine/ident/ident_fixtures.hpp"

namespace pitwall::envelope_fit_test {
namespace {

using engine::Car;
using engine::EnvelopeAxis;
using engine::ident::EnvelopeFit;
using engine::ident::FitParameter;
using engine::ident::ForcePoints;

constexpr double kMassKg = 780.0;

// The car whose envelope the points lie on: the public car with every half-axis changed.
Car known_car() {
  Car c = ident_fixtures::public_car();
  c.lateral = {3.1, 35.0, 15500.0};
  c.traction = {2.1, 0.0, 8400.0};
  c.braking = {2.0, 0.0, 16000.0};
  return c;
}

double at(const Car& car, const EnvelopeAxis& axis, double v) {
  return engine::physics::envelope_force_n(axis, v, kMassKg, car.mass_nominal_kg);
}

// Per 5 m/s band from v_lo to v_hi: `on` points on the envelope, `inside` points at 40-95 % of
// it and `outliers` points at 120-140 % of it, on each axis. Traction points are only generated
// in bands where even an outlier stays below 450 kW of wheel power, under the fit's power filter
// (80 % of the full power unit's ~660 kW): points above it say nothing about the tyres.
ForcePoints synthetic_points(const Car& car, int on, int inside, int outliers, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> within(0.2, 4.8);
  std::uniform_real_distribution<double> interior(0.40, 0.95);
  std::uniform_real_distribution<double> lift(1.20, 1.40);
  ForcePoints p;
  auto add = [&](double v, double longitudinal, double lateral) {
    p.v_mps.push_back(v);
    p.longitudinal_n.push_back(longitudinal);
    p.lateral_n.push_back(lateral);
  };
  for (double lo = 10.0; lo < 90.0; lo += 5.0) {
    // Whole bands only: a band cut by the power filter keeps its interior points only, and its
    // k-th largest force would lie below the envelope.
    const double v_hi = lo + 5.0;
    const bool traction_band = 1.4 * at(car, car.traction, v_hi) * v_hi < 450e3;
    auto points = [&](int count, auto factor) {
      for (int k = 0; k < count; ++k) {
        const double v = lo + within(rng);
        const double f = factor();
        // Lateral: at the limit with no longitudinal force (a mid-corner).
        add(v, 0.0, f * at(car, car.lateral, v));
        // Braking: at the limit, straight line.
        add(v, -f * at(car, car.braking, v), 0.0);
        // Traction, below the power unit's reach.
        if (traction_band) add(v, f * at(car, car.traction, v), 0.0);
      }
    };
    points(on, [] { return 1.0; });
    points(inside, [&] { return interior(rng); });
    points(outliers, [&] { return lift(rng); });
  }
  return p;
}

const std::vector<FitParameter> kFree{FitParameter::kC1,         FitParameter::kC2,
                                      FitParameter::kC3,         FitParameter::kTractionD1,
                                      FitParameter::kTractionD3, FitParameter::kBrakingD1,
                                      FitParameter::kBrakingD3};

EnvelopeFit fit(const ForcePoints& points, int rank) {
  return engine::ident::fit_envelope({points}, {kMassKg}, ident_fixtures::public_car(),
                                     ident_fixtures::rules_2014_2021(), kFree, 5.0, rank);
}

// The largest relative difference of two half-axes over 25..85 m/s.
double worst_relative(const Car& fitted, const EnvelopeAxis& a, const Car& truth,
                      const EnvelopeAxis& b, double v_hi = 85.0) {
  double worst = 0.0;
  for (double v = 25.0; v <= v_hi; v += 5.0)
    worst = std::max(worst, std::abs(at(fitted, a, v) / at(truth, b, v) - 1.0));
  return worst;
}

TEST(EnvelopeFit, RecoversAKnownEnvelopeDespiteOutliersFewerThanTheRank) {
  const Car truth = known_car();
  // Three points on the envelope, eight inside and two outliers per band, rank 3: the band's
  // third-largest force is on the envelope.
  const EnvelopeFit f = fit(synthetic_points(truth, 3, 8, 2, 5), 3);
  ASSERT_EQ(f.axes.size(), 3u);
  for (const auto& axis : f.axes) {
    EXPECT_TRUE(axis.fitted) << axis.axis;
    // Lateral and braking: the 16 bands of 10-90 m/s; traction: the 4 below the power filter.
    EXPECT_EQ(axis.bands.size(), axis.axis == "traction" ? 4u : 16u) << axis.axis;
  }
  EXPECT_TRUE(f.warnings.empty());
  const Car& c = f.car;
  // Every band's envelope point lies exactly on the known axis, so the fit is the known axis but
  // for the weak pull towards the start car (a tenth of one band's weight). Measured: the lateral
  // axis within 1 % over 25-85 m/s while c2 is 48.6 against the known 35 (c1 2.97, c3 15186):
  // over one lap's speeds the three terms are nearly collinear, so the half-axis is asserted, not
  // c2. Braking d1 2.009 (2.0), d3 15961 (16000); traction d1 1.84 (2.1), d3 8547 (8400) from 4
  // bands.
  EXPECT_LT(worst_relative(c, c.lateral, truth, truth.lateral), 0.01);
  EXPECT_LT(worst_relative(c, c.braking, truth, truth.braking), 0.01);
  EXPECT_LT(worst_relative(c, c.traction, truth, truth.traction, 30.0), 0.01);
  EXPECT_NEAR(c.lateral.constant_n, truth.lateral.constant_n, 0.05 * truth.lateral.constant_n);
  EXPECT_NEAR(c.braking.quadratic_n_s2_per_m2, truth.braking.quadratic_n_s2_per_m2, 0.05);
  EXPECT_NEAR(c.braking.constant_n, truth.braking.constant_n, 0.02 * truth.braking.constant_n);
  EXPECT_NEAR(c.traction.constant_n, truth.traction.constant_n, 0.03 * truth.traction.constant_n);
  // Held coefficients stay the start car's.
  EXPECT_EQ(c.traction.linear_n_s_per_m, ident_fixtures::public_car().traction.linear_n_s_per_m);
  EXPECT_EQ(c.braking.linear_n_s_per_m, ident_fixtures::public_car().braking.linear_n_s_per_m);
  EXPECT_EQ(c.cd0_kg_per_m, ident_fixtures::public_car().cd0_kg_per_m);
}

TEST(EnvelopeFit, OutliersAsManyAsTheRankLiftTheEnvelope) {
  // The contrast: with rank 1 the same points' outliers become the envelope (20-40 % high).
  const Car truth = known_car();
  const EnvelopeFit f = fit(synthetic_points(truth, 3, 8, 2, 5), 1);
  double low = 1e9;
  for (double v = 30.0; v <= 80.0; v += 10.0)
    low = std::min(low, at(f.car, f.car.lateral, v) / at(truth, truth.lateral, v));
  EXPECT_GT(low, 1.1);
}

TEST(EnvelopeFit, BandsWithTooFewPointsKeepTheStartAxisAndWarn) {
  // One point per band: no band holds 2 * rank points.
  const EnvelopeFit f = fit(synthetic_points(known_car(), 1, 0, 0, 9), 3);
  for (const auto& axis : f.axes) EXPECT_FALSE(axis.fitted) << axis.axis;
  EXPECT_EQ(f.warnings.size(), 3u);
  const Car start = ident_fixtures::public_car();
  EXPECT_EQ(f.car.lateral.constant_n, start.lateral.constant_n);
  EXPECT_EQ(f.car.braking.quadratic_n_s2_per_m2, start.braking.quadratic_n_s2_per_m2);
}

TEST(EnvelopeFit, ForcePointsAreNewtonsSecondLaw) {
  // A flat circle of radius 200 m: lateral m v^2 / R, longitudinal m a + drag.
  engine::Track t;
  t.name = "circle";
  t.length_m = 2.0 * std::numbers::pi * 200.0;
  const int n = 400;
  t.step_m = t.length_m / n;
  for (int i = 0; i < n; ++i) {
    t.s_m.push_back(i * t.step_m);
    t.curvature_per_m.push_back(1.0 / 200.0);
    t.slope_rad.push_back(0.0);
  }
  const Car car = ident_fixtures::public_car();
  const std::vector<double> v{30.0, 50.0}, a{2.0, -5.0}, s{10.0, 700.0};
  const ForcePoints p = engine::ident::force_points(v, a, s, t, car, kMassKg);
  for (std::size_t j = 0; j < 2; ++j) {
    const double drag = (car.cd0_kg_per_m + car.cd1_kg / 200.0) * v[j] * v[j] +
                        kMassKg * car.gravity_mps2 * car.c_roll;
    EXPECT_NEAR(p.longitudinal_n[j], kMassKg * a[j] + drag, 1e-6);
    EXPECT_NEAR(p.lateral_n[j], kMassKg * v[j] * v[j] / 200.0, 1e-6);
    EXPECT_EQ(p.v_mps[j], v[j]);
  }
}

}  // namespace
}  // namespace pitwall::envelope_fit_test
