// A fuel-limited Bahrain lap (public car, 65 MJ): the solution satisfies every constraint of
// Problem 2 in physical units, its energies close, and its trajectories are consistent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/lap/lap_solver.hpp"
#include "engine/model/physics.hpp"
#include "tests/engine/lap/lap_fixtures.hpp"

namespace pitwall {
namespace {

using engine::LapProblem;
using engine::LapSolution;

class FuelLimitedBahrain : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    problem_ = new LapProblem(lap_fixtures::nominal_problem(lap_fixtures::sakhir_track(5.0)));
    problem_->fuel_j = 65e6;
    solution_ = new LapSolution(engine::solve_lap(*problem_));
  }
  static void TearDownTestSuite() {
    delete solution_;
    delete problem_;
  }
  static const LapProblem& p() { return *problem_; }
  static const LapSolution& s() { return *solution_; }

 private:
  static LapProblem* problem_;
  static LapSolution* solution_;
};
LapProblem* FuelLimitedBahrain::problem_ = nullptr;
LapSolution* FuelLimitedBahrain::solution_ = nullptr;

TEST_F(FuelLimitedBahrain, ConvergesToAPlausibleLap) {
  ASSERT_EQ(s().status, engine::LapStatus::kOptimal) << s().reason;
  EXPECT_GT(s().lap_time_s, 90.0);
  EXPECT_LT(s().lap_time_s, 100.0);
  // The fuel binds: more fuel would make the lap faster.
  EXPECT_LT(s().sensitivities.dt_dfuel_s_per_j, 0.0);
  EXPECT_TRUE(s().sensitivities.valid);
}

TEST_F(FuelLimitedBahrain, EnergiesClose) {
  const auto& e = s().energy;
  EXPECT_NEAR(e.fuel_j, p().fuel_j, 1e3);                    // (36)
  EXPECT_NEAR(e.battery_delta_j, p().battery_delta_j, 1e3);  // (39)
  EXPECT_LE(e.es_to_k_j, p().rules.es_to_k_max_per_lap_j + 1e3);
  EXPECT_LE(e.k_to_es_j, p().rules.k_to_es_max_per_lap_j + 1e3);
  EXPECT_GT(e.mgu_h_j, 0.0);
  // The trajectories integrate to the same totals.
  const auto& t = s().trajectory;
  const std::size_t n = t.s_m.size();
  const double dt_last = s().lap_time_s - t.t_s[n - 1];
  EXPECT_NEAR(t.e_f_j[n - 1] + t.p_f_w[n - 1] * dt_last, e.fuel_j, 1.0);
  EXPECT_NEAR(t.e_b_j[0], p().battery_init_j, 1e-9);
}

TEST_F(FuelLimitedBahrain, TrajectoriesAreConsistent) {
  const auto& t = s().trajectory;
  const std::size_t n = p().track.size();
  for (const auto* v : {&t.s_m, &t.t_s, &t.v_mps, &t.p_f_w, &t.p_e_w, &t.p_k_w, &t.p_h_w, &t.p_b_w,
                        &t.e_f_j, &t.e_b_j, &t.p_brake_front_w, &t.p_brake_rear_w, &t.r_wg,
                        &t.brake_balance_slack_w, &t.grip_traction, &t.grip_braking})
    ASSERT_EQ(v->size(), n);
  EXPECT_EQ(t.t_s[0], 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    EXPECT_GT(t.t_s[i], t.t_s[i - 1]);
    // dt = 2 ds / (v0 + v1) (14).
    EXPECT_NEAR(t.t_s[i] - t.t_s[i - 1], 2.0 * p().track.step_m / (t.v_mps[i - 1] + t.v_mps[i]),
                1e-9);
  }
  const auto& car = p().car;
  for (std::size_t i = 0; i < n; ++i) {
    // (28)-(29) from the reported fuel power and waste-gate position.
    EXPECT_NEAR(t.p_e_w[i], engine::physics::engine_power_w(car, t.p_f_w[i], t.r_wg[i]), 1.0);
    EXPECT_NEAR(t.p_h_w[i], engine::physics::mgu_h_power_w(car, t.p_f_w[i], t.r_wg[i]), 1.0);
    EXPECT_LE(t.p_h_w[i], 1e-6);
  }
}

TEST_F(FuelLimitedBahrain, PowerAndGripLimitsHold) {
  const auto& t = s().trajectory;
  const double p_f_max = engine::fuel_power_max_w(p().rules, p().car.h_lhv_j_per_kg);
  for (std::size_t i = 0; i < t.s_m.size(); ++i) {
    EXPECT_GE(t.p_f_w[i], -1e-3);
    EXPECT_LE(t.p_f_w[i], p_f_max + 1.0);  // (26)-(27)
    EXPECT_LE(std::abs(t.p_k_w[i]), 120e3 + 1.0);
    EXPECT_GE(t.r_wg[i], 0.0);
    EXPECT_LE(t.r_wg[i], 1.0);
    EXPECT_LE(t.grip_traction[i], 1.0 + 1e-6);  // (46)
    EXPECT_LE(t.grip_braking[i], 1.0 + 1e-6);   // (47)
  }
  EXPECT_LE(s().diagnostics.max_grip_usage, 1.0 + 1e-6);
  EXPECT_GT(s().diagnostics.max_grip_usage, 0.999);  // the car is on the limit somewhere
}

TEST_F(FuelLimitedBahrain, BrakeBalanceHolds) {
  const auto& t = s().trajectory;
  const auto& car = p().car;
  constexpr double kTolW = 1.0;
  for (std::size_t i = 0; i < t.s_m.size(); ++i) {
    const double front = t.p_brake_front_w[i], rear = t.p_brake_rear_w[i];
    const double eps = t.brake_balance_slack_w[i];
    EXPECT_GE(front, -kTolW);  // (23)
    EXPECT_GE(rear, -kTolW);
    EXPECT_GE(eps, -kTolW);  // (53)
    EXPECT_LE(std::min(front + rear, eps), kTolW) << "(54) at node " << i;
    EXPECT_GE(front - car.k_bb_fric * rear, -kTolW) << "(55) at node " << i;
    // (52): (P_e + P_e0) + P_k - P_brk,r = -k_tot P_brk,f + eps.
    EXPECT_NEAR(t.p_e_w[i] + car.p_e0_w + t.p_k_w[i] - rear, -car.k_bb_tot * front + eps, 1e-3);
  }
  EXPECT_LE(s().diagnostics.complementarity_max_w, kTolW);
  EXPECT_LE(s().diagnostics.mgu_k_split_max_w, kTolW);
}

TEST_F(FuelLimitedBahrain, LiftsAndCoastsAtTheEndOfStraights) {
  // The fuel binds, so somewhere at speed the engine is off with no brakes applied.
  const auto& t = s().trajectory;
  int coasting = 0;
  for (std::size_t i = 0; i < t.s_m.size(); ++i)
    if (t.v_mps[i] > 60.0 && t.p_f_w[i] < 1e3 && t.p_brake_front_w[i] < 1e3) ++coasting;
  EXPECT_GT(coasting, 5);
}

}  // namespace
}  // namespace pitwall
