// QSS on straights: acceleration and braking match an independent fine-step RK4 integration
// of the longitudinal equation (15), and the top speed is the drag-power balance.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "engine/qss/qss.hpp"
#include "qss_test_util.hpp"

namespace pitwall::straight_test {
namespace {

constexpr double kMass = 807.0;

// The power unit's peak, computed here from the car's figures: engine at 100 kg/h with the
// waste-gate open (the more efficient position for this car), MGU-K at 120 kW.
double pu_peak_w(const engine::Car& c) {
  const double p_f = 100.0 / 3600.0 * c.h_lhv_j_per_kg;
  return std::max(c.eta_e_wg_open, c.eta_e_wg_closed) * p_f - c.p_e0_w + 120e3;
}

double drag_n(const engine::Car& c, double v) {
  return c.cd0_kg_per_m * v * v + c.c_roll * kMass * c.gravity_mps2;
}

double axis_n(const engine::EnvelopeAxis& a, const engine::Car& c, double v) {
  return a.quadratic_n_s2_per_m2 * v * v + a.linear_n_s_per_m * v +
         a.constant_n * kMass / c.mass_nominal_kg;
}

// dv/ds = (F - F_d) / (m v), F = min(c_s P / v, F_p,max+) accelerating or -F_p,max- braking.
double dv_ds(const engine::Car& c, double v, bool braking) {
  const double f = braking ? -axis_n(c.braking, c, v)
                           : std::min(c.c_s * pu_peak_w(c) / v, axis_n(c.traction, c, v));
  return (f - drag_n(c, v)) / (kMass * v);
}

// Classic RK4 in v over distance (signed step h: negative integrates backwards).
double integrate(const engine::Car& c, double v, double distance, bool braking) {
  const int n = static_cast<int>(std::ceil(std::abs(distance) / 0.01));
  const double h = distance / n;
  for (int i = 0; i < n; ++i) {
    const double k1 = dv_ds(c, v, braking);
    const double k2 = dv_ds(c, v + 0.5 * h * k1, braking);
    const double k3 = dv_ds(c, v + 0.5 * h * k2, braking);
    const double k4 = dv_ds(c, v + h * k3, braking);
    v += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return v;
}

double top_speed_balance(const engine::Car& c) {
  double lo = 10.0, hi = 200.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (c.c_s * pu_peak_w(c) / mid > drag_n(c, mid) ? lo : hi) = mid;
  }
  return lo;
}

// A straight loop with a hairpin: the speed is capped at v_hairpin at sample 0.
engine::QssResult straight_with_hairpin(double length_m, double v_hairpin) {
  const auto track = test::uniform_track("straight", length_m, 0.0);
  engine::QssOptions options{kMass, std::vector<double>(track.size(), 1e9), 2.0};
  options.speed_cap_mps[0] = v_hairpin;
  return engine::simulate_qss(track, test::public_car(), test::hybrid_rules(), options);
}

TEST(QssStraight, AccelerationAndBrakingMatchAnIndependentIntegration) {
  const engine::Car car = test::public_car();
  const double length = 3000.0, v0 = 20.0;
  const auto r = straight_with_hairpin(length, v0);
  const auto track = test::uniform_track("straight", length, 0.0);
  ASSERT_EQ(r.v_mps.size(), track.size());
  EXPECT_DOUBLE_EQ(r.v_mps[0], v0);
  // Walk along the lap integrating the reference in the same direction as the QSS passes.
  std::size_t accelerating = 0, braking = 0;
  double v_fwd = v0;
  std::vector<double> v_bwd(track.size());
  double v = v0;  // from s = S back to each sample
  for (std::size_t k = track.size(); k-- > 0;) {
    const double s_next = k + 1 < track.size() ? track.s_m[k + 1] : length;
    v = integrate(car, v, -(s_next - track.s_m[k]), true);
    v_bwd[k] = v;
  }
  for (std::size_t i = 1; i < track.size(); ++i) {
    v_fwd = integrate(car, v_fwd, track.s_m[i] - track.s_m[i - 1], false);
    const double expected = std::min(v_fwd, v_bwd[i]);
    ASSERT_NEAR(r.v_mps[i], expected, 2e-5 * expected) << "s = " << track.s_m[i];
    (v_fwd < v_bwd[i] ? accelerating : braking)++;
  }
  // Both phases were exercised: a long full-power run and a braking zone.
  EXPECT_GT(accelerating, 400u);
  EXPECT_GT(braking, 15u);
  // Flat out on the straight the engine burns fuel at the regulation's limit.
  const double p_f_max = 100.0 / 3600.0 * car.h_lhv_j_per_kg;
  EXPECT_NEAR(r.p_f_w[300], p_f_max, 1e-4 * p_f_max);
  EXPECT_DOUBLE_EQ(r.p_k_w[300], 120e3);
}

TEST(QssStraight, TopSpeedOnALongStraightIsTheDragPowerBalance) {
  const engine::Car car = test::public_car();
  const double balance = top_speed_balance(car);
  // 20 km: the approach to the balance is exponential with a length scale of ~300 m.
  const auto r = straight_with_hairpin(20000.0, 20.0);
  EXPECT_NEAR(r.top_speed_mps, balance, 1e-6 * balance);
  // Near the reference's 320.7 km/h (car-f1-2021.md sanity check; it uses a 752-862 kg car).
  EXPECT_NEAR(balance * 3.6, 320.7, 0.5);
}

TEST(QssStraight, LoopWithoutCornersRunsAtTopSpeedEverywhere) {
  const engine::Car car = test::public_car();
  const auto track = test::uniform_track("straight", 5000.0, 0.0);
  const auto r = engine::simulate_qss(track, car, test::hybrid_rules(), {kMass, {}, 2.0});
  const double balance = top_speed_balance(car);
  for (const double v : r.v_mps) ASSERT_NEAR(v, balance, 1e-9 * balance);
  EXPECT_NEAR(r.lap_time_s, 5000.0 / balance, 1e-9 * r.lap_time_s);
}

}  // namespace
}  // namespace pitwall::straight_test
