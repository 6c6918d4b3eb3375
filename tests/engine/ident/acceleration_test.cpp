// The longitudinal acceleration from a measured speed trace (acceleration.hpp): on a known speed
// profile sampled like the timing feed, the smoother's slope is close to the exact derivative and
// well below the noise of difference quotients; on a quadratic without rounding it is exact.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/ident/acceleration.hpp"

namespace pitwall {
namespace {

using engine::ident::smooth_speed_trace;
using engine::ident::SmoothedTrace;

// v(t) = 60 + 20 sin(0.4 t) m/s: +-8 m/s^2, a period of 15.7 s, like a lap's straights and
// corners. Sampled at 4 Hz with +-0.04 s jitter over 90 s, rounded to 1 km/h.
struct Trace {
  std::vector<double> t, v, a_exact;
};

Trace sine_trace(bool round_to_kmh, unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.04, 0.04);
  Trace tr;
  for (int k = 0; k < 360; ++k) {
    const double t = 0.25 * k + jitter(rng);
    const double v = 60.0 + 20.0 * std::sin(0.4 * t);
    tr.t.push_back(t);
    tr.v.push_back(round_to_kmh ? std::round(v * 3.6) / 3.6 : v);
    tr.a_exact.push_back(8.0 * std::cos(0.4 * t));
  }
  return tr;
}

// RMS of a - exact over the samples at least `edge_s` from either end (the ends see a one-sided
// window; they are checked separately).
double rms_error(const std::vector<double>& t, const std::vector<double>& a,
                 const std::vector<double>& exact, double edge_s) {
  double sum2 = 0.0;
  int n = 0;
  for (std::size_t j = 0; j < a.size(); ++j) {
    if (t[j] < t.front() + edge_s || t[j] > t.back() - edge_s) continue;
    sum2 += (a[j] - exact[j]) * (a[j] - exact[j]);
    ++n;
  }
  return std::sqrt(sum2 / n);
}

// Forward differences (v[j+1] - v[j]) / dt: what a smoother must beat.
std::vector<double> forward_differences(const Trace& tr) {
  std::vector<double> a(tr.v.size());
  for (std::size_t j = 0; j + 1 < tr.v.size(); ++j)
    a[j] = (tr.v[j + 1] - tr.v[j]) / (tr.t[j + 1] - tr.t[j]);
  a.back() = a[a.size() - 2];
  return a;
}

// Central differences over the two neighbours.
std::vector<double> central_differences(const Trace& tr) {
  std::vector<double> a(tr.v.size());
  for (std::size_t j = 1; j + 1 < tr.v.size(); ++j)
    a[j] = (tr.v[j + 1] - tr.v[j - 1]) / (tr.t[j + 1] - tr.t[j - 1]);
  a.front() = a[1];
  a.back() = a[a.size() - 2];
  return a;
}

// Measured on this trace (seed 3): the smoother at the default 0.5 s half window 0.24 m/s^2 RMS,
// at 1.0 s 0.08; forward differences 0.55, central differences 0.24, the smoother's slope with
// the wrong sign 11.3. The rounding alone, 0.08 m/s RMS, over neighbours 0.25 s apart is the
// floor of any three-point slope: 0.08 sqrt(2) / 0.5 s = 0.23 m/s^2.
TEST(Acceleration, SmoothedSlopeOfARoundedSineIsCloseToTheDerivative) {
  const Trace tr = sine_trace(true);
  const SmoothedTrace s = smooth_speed_trace(tr.t, tr.v, 0.5);
  ASSERT_EQ(s.acceleration_mps2.size(), tr.t.size());
  ASSERT_EQ(s.speed_mps.size(), tr.t.size());
  const double smooth = rms_error(tr.t, s.acceleration_mps2, tr.a_exact, 1.0);
  const double forward = rms_error(tr.t, forward_differences(tr), tr.a_exact, 1.0);
  std::vector<double> negated = s.acceleration_mps2;
  for (double& a : negated) a = -a;
  const double wrong_sign = rms_error(tr.t, negated, tr.a_exact, 1.0);
  // 0.3 m/s^2: above the three-point floor, below forward differences (0.55) and far below a
  // slope of the wrong sign.
  EXPECT_LT(smooth, 0.3);
  EXPECT_GT(forward, 0.3);
  EXPECT_GT(wrong_sign, 0.3);
  // The ends, where the window is one-sided, are still well within the signal's +-8 m/s^2.
  EXPECT_NEAR(s.acceleration_mps2.front(), tr.a_exact.front(), 1.0);
  EXPECT_NEAR(s.acceleration_mps2.back(), tr.a_exact.back(), 1.0);
}

TEST(Acceleration, WiderWindowAveragesTheRoundingDown) {
  // At 0.5 s the tricube weights of the samples 0.5 s away are ~0 and the fit is a three-point
  // slope, no better than central differences. At 1.0 s it averages the rounding down: 0.08
  // m/s^2 measured, a third of central differences' 0.24.
  const Trace tr = sine_trace(true);
  const double narrow =
      rms_error(tr.t, smooth_speed_trace(tr.t, tr.v, 0.5).acceleration_mps2, tr.a_exact, 1.5);
  const double wide =
      rms_error(tr.t, smooth_speed_trace(tr.t, tr.v, 1.0).acceleration_mps2, tr.a_exact, 1.5);
  const double central = rms_error(tr.t, central_differences(tr), tr.a_exact, 1.5);
  EXPECT_LT(wide, 0.12);
  EXPECT_LT(wide, 0.6 * narrow);
  EXPECT_LT(wide, 0.6 * central);
}

TEST(Acceleration, NoiseBoundHoldsOverSeeds) {
  // The bounds above are not a property of one seed.
  for (unsigned seed = 1; seed <= 8; ++seed) {
    const Trace tr = sine_trace(true, seed);
    EXPECT_LT(
        rms_error(tr.t, smooth_speed_trace(tr.t, tr.v, 0.5).acceleration_mps2, tr.a_exact, 1.0),
        0.3)
        << "seed " << seed;
    EXPECT_LT(
        rms_error(tr.t, smooth_speed_trace(tr.t, tr.v, 1.0).acceleration_mps2, tr.a_exact, 1.5),
        0.12)
        << "seed " << seed;
  }
}

TEST(Acceleration, SmoothedSpeedIsNoWorseThanTheRoundedSamples) {
  // Measured: rounded samples 0.079 m/s RMS against the truth, the 0.5 s fit's value 0.076, the
  // 1.0 s fit's lower still.
  const Trace tr = sine_trace(true);
  auto rms_speed = [&](const std::vector<double>& v) {
    double sum2 = 0.0;
    for (std::size_t j = 0; j < tr.t.size(); ++j) {
      const double exact = 60.0 + 20.0 * std::sin(0.4 * tr.t[j]);
      sum2 += (v[j] - exact) * (v[j] - exact);
    }
    return std::sqrt(sum2 / static_cast<double>(tr.t.size()));
  };
  const double raw = rms_speed(tr.v);
  EXPECT_LT(rms_speed(smooth_speed_trace(tr.t, tr.v, 0.5).speed_mps), raw);
  EXPECT_LT(rms_speed(smooth_speed_trace(tr.t, tr.v, 1.0).speed_mps), 0.8 * raw);
}

TEST(Acceleration, ExactOnAQuadraticWithoutRounding) {
  // v = 30 + 4 t - 0.3 t^2 on uneven samples: the local quadratic reproduces it, slope and
  // value, at every sample including the ends.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> step(0.15, 0.35);
  std::vector<double> t{0.0}, v;
  while (t.size() < 80) t.push_back(t.back() + step(rng));
  for (const double ti : t) v.push_back(30.0 + 4.0 * ti - 0.3 * ti * ti);
  for (const double half_window : {0.3, 0.5, 1.5}) {
    const SmoothedTrace s = smooth_speed_trace(t, v, half_window);
    for (std::size_t j = 0; j < t.size(); ++j) {
      EXPECT_NEAR(s.acceleration_mps2[j], 4.0 - 0.6 * t[j], 1e-8) << "t " << t[j];
      EXPECT_NEAR(s.speed_mps[j], v[j], 1e-8) << "t " << t[j];
    }
  }
}

TEST(Acceleration, ShortTracesWidenTheWindowToFourSamples) {
  // Three samples 1 s apart with a 0.1 s half window: the window is widened, the slope of the
  // line through them is found.
  const std::vector<double> t{0.0, 1.0, 2.0};
  const std::vector<double> v{10.0, 12.0, 14.0};
  // Not to 1e-9: the widened window's farthest sample sits at the tricube's edge (weight ~3e-11),
  // so the 3x3 normal equations are nearly singular and the slope is found to ~1e-5.
  const SmoothedTrace s = smooth_speed_trace(t, v, 0.1);
  for (std::size_t j = 0; j < 3; ++j) EXPECT_NEAR(s.acceleration_mps2[j], 2.0, 1e-3);
}

}  // namespace
}  // namespace pitwall
