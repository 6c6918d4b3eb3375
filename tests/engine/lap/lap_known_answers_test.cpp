// Known optima: a circle driven at constant speed, grip-limited and fuel-limited (both
// analytic up to a scalar root), and the QSS lap of the same model with energy unconstrained.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "engine/lap/lap_solver.hpp"
#include "engine/model/physics.hpp"
#include "engine/qss/qss.hpp"
#include "tests/engine/lap/lap_fixtures.hpp"

namespace pitwall {
namespace {

using engine::LapProblem;

double bisect(double lo, double hi, const std::function<double(double)>& f) {
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    ((f(lo) > 0.0) == (f(mid) > 0.0) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

constexpr double kRadiusM = 100.0;

LapProblem circle_problem() {
  LapProblem p = lap_fixtures::nominal_problem(lap_fixtures::circle_track(kRadiusM, 126));
  return p;
}

// Steady state on the circle: the speed at which drag F_d(v) and the lateral force use the
// whole traction half-ellipse, (F_d / F_p,max+)^2 + (m v^2 / R / F_lat,max)^2 = 1.
double grip_limited_speed(const LapProblem& p) {
  const auto& car = p.car;
  const double m = p.mass_kg, k = 1.0 / kRadiusM;
  return bisect(10.0, 100.0, [&](double v) {
    const double fd = engine::physics::drag_force_n(car, v, k, 0.0, m);
    const double fp = engine::physics::envelope_force_n(car.traction, v, m, car.mass_nominal_kg);
    const double fl = engine::physics::envelope_force_n(car.lateral, v, m, car.mass_nominal_kg);
    return std::pow(fd / fp, 2) + std::pow(m * v * v * k / fl, 2) - 1.0;
  });
}

TEST(Circle, GripLimitedLapIsTheSteadyState) {
  LapProblem p = circle_problem();
  p.model = {false, false, false, false};  // energy free: only grip and power limit
  const auto sol = engine::solve_lap(p);
  ASSERT_TRUE(sol.converged()) << sol.reason;
  const double v = grip_limited_speed(p);
  EXPECT_NEAR(sol.lap_time_s, 2.0 * std::numbers::pi * kRadiusM / v, 1e-5);
  for (double vi : sol.trajectory.v_mps) EXPECT_NEAR(vi, v, 1e-4);
}

TEST(Circle, FuelLimitedLapIsTheSteadyStateOfTheFuelBudget) {
  LapProblem p = circle_problem();
  // No MGU-H and no auxiliaries: then no electrical path can beat the engine, the MGU-K stays
  // off, the waste-gate opens (eta_e,open is the larger) and the lap is a steady state with
  //   c_s (eta_e,open P_f - P_e0) = F_d(v) v,   P_f = Delta E_f v / (2 pi R).
  p.car.has_mgu_h = false;
  p.car.p_aux_w = 0.0;
  const auto& car = p.car;
  const double m = p.mass_kg, k = 1.0 / kRadiusM, len = 2.0 * std::numbers::pi * kRadiusM;
  const double v_grip = grip_limited_speed(p);
  auto fuel_at = [&](double v) {
    const double fd = engine::physics::drag_force_n(car, v, k, 0.0, m);
    return (fd * v / car.c_s + car.p_e0_w) / car.eta_e_wg_open * len / v;
  };
  // Fuel per lap falls with speed at first (engine drag P_e0 over a long lap), then rises; the
  // fastest steady state within the budget is on the rising side.
  double v_lo = 5.0, v_hi = v_grip;
  for (int it = 0; it < 200; ++it) {  // golden-section search for the fuel minimum
    const double a = v_hi - 0.618 * (v_hi - v_lo), b = v_lo + 0.618 * (v_hi - v_lo);
    (fuel_at(a) < fuel_at(b) ? v_hi : v_lo) = fuel_at(a) < fuel_at(b) ? b : a;
  }
  p.fuel_j = 0.9 * fuel_at(v_grip);
  ASSERT_GT(p.fuel_j, fuel_at(v_lo));
  const double v = bisect(v_lo, v_grip, [&](double u) { return fuel_at(u) - p.fuel_j; });
  const auto sol = engine::solve_lap(p);
  ASSERT_TRUE(sol.converged()) << sol.reason;
  EXPECT_NEAR(sol.lap_time_s, len / v, 1e-4);
  for (std::size_t i = 0; i < sol.trajectory.v_mps.size(); ++i) {
    EXPECT_NEAR(sol.trajectory.v_mps[i], v, 1e-3);
    EXPECT_NEAR(sol.trajectory.r_wg[i], 1.0, 1e-4);
    EXPECT_NEAR(sol.trajectory.p_k_w[i], 0.0, 10.0);
  }
  // Analytic sensitivity: T = L / v(E), dT/dE = -(L / v^2) / (dE/dv).
  const double h = 1e-4 * v;
  const double de_dv = (fuel_at(v + h) - fuel_at(v - h)) / (2.0 * h);
  EXPECT_NEAR(sol.sensitivities.dt_dfuel_s_per_j, -(len / (v * v)) / de_dv,
              1e-3 * std::abs(len / (v * v) / de_dv));
}

// With unlimited energy and no brake-balance coupling the NLP is the QSS lap of the same model.
// The NLP's grip discretisation is second-order, the QSS one (zero-order hold of the geometry)
// first-order, so both converge to the same lap: the NLP at 5 m must lie within 0.1 % of the QSS
// extrapolated from 2.5 m and 1.25 m, and must not beat that limit by more than its own
// discretisation error (5 m against 2.5 m).
TEST(QssConsistency, EnergyFreeNlpReproducesTheQssLap) {
  auto qss_time = [](double step) {
    const LapProblem p = lap_fixtures::nominal_problem(lap_fixtures::sakhir_track(step));
    engine::QssOptions o;
    o.mass_kg = p.mass_kg;
    return engine::simulate_qss(p.track, p.car, p.rules, o).lap_time_s;
  };
  const double q2 = qss_time(2.5), q1 = qss_time(1.25);
  const double qss_limit = 2.0 * q1 - q2;  // Richardson, first order

  LapProblem p = lap_fixtures::nominal_problem(lap_fixtures::sakhir_track(5.0));
  p.model = {false, false, false, false};
  const auto sol = engine::solve_lap(p);
  ASSERT_TRUE(sol.converged()) << sol.reason;
  EXPECT_NEAR(sol.lap_time_s, qss_limit, 1e-3 * qss_limit);
  LapProblem coarse_problem = p;
  coarse_problem.track = lap_fixtures::sakhir_track(10.0);
  const auto coarse = engine::solve_lap(coarse_problem);
  ASSERT_TRUE(coarse.converged()) << coarse.reason;
  // Second order: the 5 m error is about a quarter of the 10 m - 5 m difference.
  const double own_error = std::abs(coarse.lap_time_s - sol.lap_time_s) / 3.0;
  EXPECT_GT(sol.lap_time_s, qss_limit - 2.0 * own_error - 1e-3);
}

}  // namespace
}  // namespace pitwall
