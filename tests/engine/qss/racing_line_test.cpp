// QSS on a real racing line (public Sakhir line): the profile is periodic, feasible and as fast
// as the envelope allows at every step; the energies close; the brake-by-wire split obeys
// (51)-(55); and a lighter car laps faster.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "api/track_io.hpp"
#include "engine/model/physics.hpp"
#include "engine/qss/point_mass.hpp"
#include "engine/qss/qss.hpp"
#include "qss_test_util.hpp"

namespace pitwall::racing_line_test {
namespace {

constexpr double kMass = 807.0;

const engine::Track& sakhir() {
  static const engine::Track track = api::resolve_track(
      std::string(PITWALL_SHARED_DIR) + "/tracks/racelines/Sakhir.csv", 5.0, "track");
  return track;
}

const engine::QssResult& sakhir_lap() {
  static const engine::QssResult r =
      engine::simulate_qss(sakhir(), test::public_car(), test::hybrid_rules(), {kMass, {}, 2.0});
  return r;
}

engine::qss::StepGeometry step(const engine::Track& t, std::size_t i) {
  const double next = i + 1 < t.size() ? t.s_m[i + 1] : t.length_m;
  return {next - t.s_m[i], t.curvature_per_m[i], t.slope_rad.empty() ? 0.0 : t.slope_rad[i]};
}

TEST(QssRacingLine, ProfileIsFeasibleAndTightEverywhereIncludingTheWrap) {
  const auto& t = sakhir();
  const auto& r = sakhir_lap();
  const engine::Car car = test::public_car();
  const engine::qss::PointMass model(car, test::hybrid_rules(), kMass);
  const std::size_t n = t.size();
  const auto& v = r.v_mps;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;  // i = n - 1 is the step from s = S - ds to s = S = 0
    const double tol = 1e-9 * v[i];
    // Feasible: no faster than full power, no slower than full braking, within the grip.
    ASSERT_LE(v[j], model.accelerate(v[i], step(t, i)) + tol) << i;
    ASSERT_LE(v[i], model.brake_backward(v[j], step(t, i)) + tol) << i;
    ASSERT_LE(v[i],
              engine::physics::lateral_speed_limit_mps(car, t.curvature_per_m[i], kMass) + tol)
        << i;
  }
  // Tight: each sample is as fast as one of its constraints allows (accelerating from the
  // previous sample, braking for the next one, or the lateral limit), so no sample could go
  // faster and the profile is the fastest feasible one.
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t prev = (i + n - 1) % n, next = (i + 1) % n;
    const double tol = 1e-9 * v[i];
    const double reach = model.accelerate(v[prev], step(t, prev));
    const double enter = model.brake_backward(v[next], step(t, i));
    const double cap = engine::physics::lateral_speed_limit_mps(car, t.curvature_per_m[i], kMass);
    ASSERT_TRUE(std::abs(v[i] - reach) <= tol || std::abs(v[i] - enter) <= tol ||
                std::abs(v[i] - cap) <= tol)
        << "sample " << i << " could be faster: v " << v[i] << ", reach " << reach << ", enter "
        << enter << ", cap " << cap;
  }
}

TEST(QssRacingLine, StartingTheLapElsewhereGivesTheSameLap) {
  // v(0) = v(S): the lap does not depend on where the loop is cut.
  const auto& t = sakhir();
  const std::size_t shift = 377;
  engine::Track rotated = t;
  for (std::size_t i = 0; i < t.size(); ++i) {
    rotated.curvature_per_m[i] = t.curvature_per_m[(i + shift) % t.size()];
    if (!t.slope_rad.empty()) rotated.slope_rad[i] = t.slope_rad[(i + shift) % t.size()];
  }
  // Only uniform sampling rotates exactly.
  ASSERT_NEAR(t.length_m, t.step_m * static_cast<double>(t.size()), 1e-6 * t.length_m);
  const auto r =
      engine::simulate_qss(rotated, test::public_car(), test::hybrid_rules(), {kMass, {}, 2.0});
  const auto& base = sakhir_lap();
  EXPECT_NEAR(r.lap_time_s, base.lap_time_s, 1e-9 * base.lap_time_s);
  for (std::size_t i = 0; i < t.size(); ++i) {
    ASSERT_NEAR(r.v_mps[i], base.v_mps[(i + shift) % t.size()], 1e-8) << i;
  }
}

TEST(QssRacingLine, EnergiesCloseOverTheLap) {
  const auto& t = sakhir();
  const auto& r = sakhir_lap();
  const engine::Car car = test::public_car();
  const std::size_t n = t.size();
  // Time steps from the reported clock (the last step closes the loop at lap_time_s).
  std::vector<double> dt(n);
  for (std::size_t i = 0; i < n; ++i) {
    dt[i] = (i + 1 < n ? r.t_s[i + 1] : r.lap_time_s) - r.t_s[i];
    ASSERT_GT(dt[i], 0.0);
  }
  // Powers are step means: energy = sum of P_i dt_i.
  auto integral = [&](auto f) {
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) sum += f(i) * dt[i];
    return sum;
  };
  EXPECT_NEAR(r.fuel_j, integral([&](std::size_t i) { return r.p_f_w[i]; }), 1e-6 * r.fuel_j);
  auto k_dc = [&](std::size_t i) {
    return car.alpha_k_per_w * r.p_k_w[i] * r.p_k_w[i] + r.p_k_w[i];
  };
  EXPECT_NEAR(r.es_to_k_j, integral([&](std::size_t i) { return std::max(k_dc(i), 0.0); }), 1.0);
  EXPECT_NEAR(r.k_to_es_j, integral([&](std::size_t i) { return std::max(-k_dc(i), 0.0); }), 1.0);

  // Work-energy over a closed lap: the propulsive work (22) equals the work against drag
  // (16)-(19), since the kinetic energy returns to its start value.
  const engine::qss::PointMass model(car, test::hybrid_rules(), kMass);
  const double propulsive = integral([&](std::size_t i) {
    const double p_e = engine::physics::engine_power_w(car, r.p_f_w[i], r.r_wg);
    return car.c_s * (p_e + r.p_k_w[i]) - r.p_brake_w[i];
  });
  // Drag work integrated independently: trapezoid of F_d(v) v over the reported clock.
  double resistive = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    auto drag_power = [&](std::size_t k) {
      return model.drag_force_n(r.v_mps[k], t.curvature_per_m[i], 0.0) * r.v_mps[k];
    };
    resistive += 0.5 * (drag_power(i) + drag_power((i + 1) % n)) * dt[i];
  }
  EXPECT_NEAR(propulsive, resistive, 1e-3 * resistive);

  // Fuel power stays within (26)-(27), and is at the limit (to the steps' averaging) for much
  // of the lap.
  std::size_t flat_out = 0;
  for (const double p : r.p_f_w) {
    ASSERT_GE(p, 0.0);
    ASSERT_LE(p, r.fuel_power_max_w);
    if (p >= r.fuel_power_max_w * (1.0 - 1e-4)) ++flat_out;
  }
  EXPECT_GT(flat_out, n / 2);
}

TEST(QssRacingLine, BrakingObeysTheBrakeByWireConstraints) {
  const auto& r = sakhir_lap();
  const engine::Car car = test::public_car();
  std::size_t braking = 0, full_harvest = 0;
  for (std::size_t i = 0; i < r.v_mps.size(); ++i) {
    const double front = r.p_brake_front_w[i], rear = r.p_brake_rear_w[i];
    ASSERT_GE(front, 0.0);
    ASSERT_GE(rear, 0.0);
    ASSERT_GE(r.p_k_w[i], -car.mgu_k_power_max_w - 1e-6);
    ASSERT_LE(r.p_k_w[i], car.mgu_k_power_max_w + 1e-6);
    if (front + rear == 0.0) continue;
    ++braking;
    // Fuel off while braking, so P_e + P_e0 = 0 and (52) with eps = 0 is (51).
    ASSERT_EQ(r.p_f_w[i], 0.0);
    EXPECT_NEAR(rear - r.p_k_w[i], car.k_bb_tot * front, 1e-6 * front);  // (51)
    EXPECT_GE(front, car.k_bb_fric * rear);                              // (55)
    if (r.p_k_w[i] <= -car.mgu_k_power_max_w + 1e-6) ++full_harvest;
  }
  EXPECT_GT(braking, 50u);
  EXPECT_GT(full_harvest, braking / 2);  // heavy braking harvests at the MGU-K limit
}

TEST(QssRacingLine, SplitDeliversEachStepsPropulsivePower) {
  // (22): c_s (P_e + P_k) - P_brk,f - P_brk,r equals the power the step's speed change and
  // drag need, m (v_j^2 - v_i^2) / 2 + F_d ds, over the step's time.
  const auto& t = sakhir();
  const auto& r = sakhir_lap();
  const engine::Car car = test::public_car();
  const engine::qss::PointMass model(car, test::hybrid_rules(), kMass);
  const std::size_t n = t.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    const auto g = step(t, i);
    const double dt = (j == 0 ? r.lap_time_s : r.t_s[j]) - r.t_s[i];
    const double v_rms = std::sqrt(0.5 * (r.v_mps[i] * r.v_mps[i] + r.v_mps[j] * r.v_mps[j]));
    const double needed = (0.5 * kMass * (r.v_mps[j] * r.v_mps[j] - r.v_mps[i] * r.v_mps[i]) +
                           model.drag_force_n(v_rms, g.curvature_per_m, g.slope_rad) * g.ds_m) /
                          dt;
    const double p_e = engine::physics::engine_power_w(car, r.p_f_w[i], r.r_wg);
    const double delivered = car.c_s * (p_e + r.p_k_w[i]) - r.p_brake_w[i];
    ASSERT_NEAR(delivered, needed, 1e-5 * std::abs(needed) + 1e-3) << i;
  }
}

TEST(QssRacingLine, LapTimeAndMassSensitivityArePlausible) {
  const auto& r = sakhir_lap();
  // Reference QSS (car-f1-2021.md): about 93.5 s; TUMFTM 2019 race pace 93.4 s.
  EXPECT_GT(r.lap_time_s, 90.0);
  EXPECT_LT(r.lap_time_s, 96.0);
  EXPECT_GT(r.apexes.size(), 6u);
  // A heavier car is slower; the reference finds about 0.018 s/kg for this envelope model.
  const auto heavy = engine::simulate_qss(sakhir(), test::public_car(), test::hybrid_rules(),
                                          {kMass + 50.0, {}, 2.0});
  const double sensitivity = (heavy.lap_time_s - r.lap_time_s) / 50.0;
  EXPECT_GT(sensitivity, 0.010);
  EXPECT_LT(sensitivity, 0.030);
}

TEST(QssRacingLine, SpeedCapHoldsThroughAPitLane) {
  // The per-sample cap of eqs. (70)-(71): 80 km/h through a 400 m stretch.
  const auto& t = sakhir();
  engine::QssOptions options{kMass, std::vector<double>(t.size(), 1e9), 2.0};
  const double limit = test::hybrid_rules().pit_lane_speed_limit_mps;
  for (std::size_t i = 0; i < 80; ++i) options.speed_cap_mps[i] = limit;
  const auto r = engine::simulate_qss(t, test::public_car(), test::hybrid_rules(), options);
  for (std::size_t i = 0; i < 80; ++i) ASSERT_LE(r.v_mps[i], limit * (1.0 + 1e-12));
  EXPECT_GT(r.lap_time_s, sakhir_lap().lap_time_s + 5.0);
}

TEST(QssInputs, BadOptionsAreInputErrors) {
  const auto track = test::uniform_track("straight", 1000.0, 0.0);
  EXPECT_THROW(
      engine::simulate_qss(track, test::public_car(), test::hybrid_rules(), {0.0, {}, 2.0}),
      engine::InputError);
  EXPECT_THROW(engine::simulate_qss(track, test::public_car(), test::hybrid_rules(),
                                    {kMass, std::vector<double>(3, 10.0), 2.0}),
               engine::InputError);
  engine::Track broken = track;
  broken.curvature_per_m.pop_back();
  EXPECT_THROW(
      engine::simulate_qss(broken, test::public_car(), test::hybrid_rules(), {kMass, {}, 2.0}),
      engine::InputError);
}

}  // namespace
}  // namespace pitwall::racing_line_test
