// The lap NLP under the 2026 power-unit rules (data/regulations/f1-2026.json, docs/model.md
// "The 2026 formulation"): the full-throttle harvest limit (C5.12.4), the Overtake lap
// (C5.2.8(ii), C5.2.10) and active aero (B7.1), each a constraint family or data of the one
// mechanism: each binds where it should, with a multiplier of the right sign, and is absent
// (the lap unchanged to the bit) where the rules, the car or the track do not have it. Energy
// closes per lap at the DC bus. On a short oval, with the public 2014-21 car given test-local
// 2026 figures (768 kg, no MGU-H, 350 kW MGU-K, Straight-Mode factors).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "api/car_io.hpp"
#include "engine/lap/lap_families.hpp"
#include "engine/lap/lap_nlp.hpp"
#include "engine/lap/lap_setup.hpp"
#include "engine/lap/lap_solver.hpp"
#include "engine/model/physics.hpp"
#include "tests/engine/lap/lap_fixtures.hpp"

namespace pitwall {
namespace {

using engine::LapProblem;
using engine::LapSolution;
using engine::lap::Family;

// Test-local 2026 figures on the public car (a 2026 car file is not part of the data).
engine::Car car_with_2026_fields() {
  engine::Car c = lap_fixtures::f1_2021_car();
  c.name = "f1-2021 with 2026 figures";
  c.mass_car_kg = 768.0;
  c.has_mgu_h = false;
  c.eta_h_wg_closed = c.eta_h_wg_open = c.alpha_h_per_w = 0.0;
  c.mgu_k_power_max_w = 500e3;  // hardware above the rules' 350 kW DC, so that the rules bind
  c.has_straight_mode = true;
  c.straight_mode = {0.6, 0.7};
  return c;
}

engine::Regulations rules_2026() {
  return api::resolve_regulations("f1-2026", "regulations");
}

// Two 900 m straights joined by 60 m half circles, sampled at 15 m: fast enough for the
// deploy taper (290 km/h) to bite, short enough to solve in a fraction of a second.
engine::Track oval() {
  return lap_fixtures::oval_track(900.0, 60.0, 15.0);
}

// The fuel of 90 % of the full-power guess lap: the lap is fuel-limited, as a race lap is.
double fuel_of(const LapProblem& p) {
  const auto limits = engine::lap::power_limits(p.car, p.rules);
  return 0.9 * engine::lap::build_problem_data(p, p.car, limits).guess.fuel_j;
}

LapProblem problem_2026() {
  LapProblem p;
  p.track = oval();
  p.car = car_with_2026_fields();
  p.rules = rules_2026();
  p.mass_kg = 800.0;
  p.battery_init_j = 2e6;
  p.variant.battery_path_bounds = true;
  p.fuel_j = fuel_of(p);
  return p;
}

LapSolution solve(const LapProblem& p) {
  auto s = engine::solve_lap(p, engine::LapOptions{});
  EXPECT_TRUE(s.converged()) << s.reason;
  return s;
}

double mean_speed(const engine::LapTrajectory& t, std::size_t i) {
  return 0.5 * (t.v_mps[i] + t.v_mps[(i + 1) % t.v_mps.size()]);
}

// DC power of the MGU-K's harvest at interval i (W, >= 0).
double dc_harvest_w(const engine::Car& car, const engine::LapTrajectory& t, std::size_t i) {
  const double p = std::min(0.0, t.p_k_w[i]);
  return -engine::physics::with_quadratic_loss(car.alpha_k_per_w, p);
}

// The multipliers of a solution's rows of `family` (per interval, or the one per-lap row).
std::vector<double> multipliers(const LapProblem& p, const LapSolution& s, Family family) {
  const auto limits = engine::lap::power_limits(p.car, p.rules);
  const auto l =
      engine::lap::make_layout(static_cast<int>(p.track.size()),
                               engine::lap::layout_rows(p, limits, s.warm_start.brake_regime));
  EXPECT_EQ(l.key(), s.warm_start.layout_key);
  std::vector<double> out;
  if (!l.has(family)) return out;
  const bool per_lap = engine::lap::descriptor(family).extent == engine::RowExtent::kPerProblem;
  for (int i = 0; i < (per_lap ? 1 : l.nodes); ++i)
    out.push_back(s.warm_start.lambda[l.row(family, per_lap ? -1 : i)]);
  return out;
}

// A lap at full fuel power (the free-fuel lap: only the flow limit (27) bounds the fuel) that
// charges the store by 1.5 MJ has to harvest on the straights, at full throttle: without the
// rule at up to 350 kW, with it at most 250 kW there.
TEST(FullThrottleHarvest, BindsAtFullThrottleWithAPositiveMultiplier) {
  LapProblem p = problem_2026();
  p.model.fuel_energy = false;
  p.battery_delta_j = 1.5e6;
  LapProblem free_rule = p;
  free_rule.rules.mgu_k_full_throttle_harvest_max_w = engine::kUnlimited;
  const auto limits = engine::lap::power_limits(p.car, p.rules);
  const double p_f_max = limits.fuel_power_max_w;
  ASSERT_NEAR(limits.harvest_max_measured_w, 350e3, 1e-6);
  ASSERT_TRUE(engine::lap::layout_rows(p, limits, {})[Family::kFullThrottleHarvest]);
  ASSERT_FALSE(engine::lap::layout_rows(free_rule,
                                        engine::lap::power_limits(p.car, free_rule.rules),
                                        {})[Family::kFullThrottleHarvest]);

  // Without the rule: harvest beyond 250 kW at (nearly) full fuel power.
  const auto without = solve(free_rule);
  double worst_without = 0.0;
  const auto& tw = without.trajectory;
  for (std::size_t i = 0; i < tw.v_mps.size(); ++i)
    if (tw.p_f_w[i] > 0.98 * p_f_max)
      worst_without = std::max(worst_without, dc_harvest_w(p.car, tw, i));
  EXPECT_GT(worst_without, 260e3);

  // With it: H <= 350 - 100 P_f / P_f,max kW everywhere, <= 250 kW at full throttle.
  const auto with = solve(p);
  const auto& t = with.trajectory;
  double excess = -1e30, at_full = 0.0;
  for (std::size_t i = 0; i < t.v_mps.size(); ++i) {
    const double bound = 350e3 - 100e3 * t.p_f_w[i] / p_f_max;
    excess = std::max(excess, dc_harvest_w(p.car, t, i) - bound);
    if (t.p_f_w[i] > 0.999 * p_f_max) at_full = std::max(at_full, dc_harvest_w(p.car, t, i));
  }
  EXPECT_LT(excess, 10.0) << "W above the full-throttle harvest line";
  EXPECT_LT(at_full, 250e3 + 1e3);
  EXPECT_GT(with.lap_time_s, without.lap_time_s + 1e-4);  // the rule costs time
  // Ipopt's multipliers of g <= 0 rows are >= 0; binding somewhere, > 0 there.
  const auto lambda = multipliers(p, with, Family::kFullThrottleHarvest);
  ASSERT_EQ(lambda.size(), p.track.size());
  EXPECT_GT(*std::max_element(lambda.begin(), lambda.end()), 1e-6);
  EXPECT_GT(*std::min_element(lambda.begin(), lambda.end()), -1e-7);
}

// The Overtake lap: the curve (ii) replaces the taper (i), so the car deploys beyond the taper
// near its top speed; and the recharge limit rises by the bonus. The curves and limits are
// test-local, of the 2026 shape, placed at the short oval's speeds (it tops out near 250 km/h)
// and energies so that they bind: taper 350 kW to 200 km/h, none from 240; Overtake 350 kW to
// 225 km/h, none from 255; recharge 0.2 MJ + 0.1 MJ.
TEST(Overtake, ReplacesTheTaperAndRaisesTheRechargeLimit) {
  LapProblem p = problem_2026();
  p.rules.mgu_k_deploy_taper = {{200.0 / 3.6, 350e3}, {240.0 / 3.6, 0.0}};
  p.rules.mgu_k_overtake_taper = {{225.0 / 3.6, 350e3}, {255.0 / 3.6, 0.0}};
  p.rules.k_to_es_max_per_lap_j = 0.2e6;
  p.rules.overtake_recharge_bonus_j = 0.1e6;
  p.battery_delta_j = -0.5e6;
  LapProblem ot = p;
  ot.overtake = true;
  const auto normal = solve(p);
  const auto over = solve(ot);
  // The curves, on laps free to deploy all they may (no lap battery energy (39), no window).
  LapProblem free_p = p;
  free_p.model.battery_energy = false;
  free_p.variant.battery_path_bounds = false;
  LapProblem free_ot = free_p;
  free_ot.overtake = true;
  const auto free_normal = solve(free_p);
  const auto free_over = solve(free_ot);
  EXPECT_LT(over.lap_time_s, normal.lap_time_s - 1e-3);
  // The recharge limit binds on both laps, at 0.2 and 0.3 MJ, with a positive multiplier.
  EXPECT_NEAR(normal.energy.k_to_es_j, 0.2e6, 1e3);
  EXPECT_NEAR(over.energy.k_to_es_j, 0.3e6, 1e3);
  for (const auto& [problem, s] : {std::pair{&p, &normal}, std::pair{&ot, &over}}) {
    const auto lambda = multipliers(*problem, *s, Family::kHarvest);
    ASSERT_EQ(lambda.size(), 1u);
    EXPECT_GT(lambda[0], 1e-6);
  }
  // Deploy within the Overtake curve everywhere, beyond the normal taper somewhere.
  const auto curve = engine::physics::smooth_deploy_taper(p.rules.mgu_k_overtake_taper, true,
                                                          engine::lap::kDeployTaperSmoothingMps);
  const auto taper =
      engine::physics::smooth_deploy_taper(p.rules, engine::lap::kDeployTaperSmoothingMps);
  EXPECT_LT(free_over.lap_time_s, free_normal.lap_time_s - 1e-2);
  const auto& t = free_over.trajectory;
  double above_curve = -1e30, above_taper = -1e30;
  for (std::size_t i = 0; i < t.v_mps.size(); ++i) {
    const double deploy =
        engine::physics::with_quadratic_loss(p.car.alpha_k_per_w, std::max(0.0, t.p_k_w[i]));
    above_curve = std::max(above_curve, deploy - smooth_deploy_taper_w(curve, mean_speed(t, i)));
    above_taper = std::max(above_taper, deploy - smooth_deploy_taper_w(taper, mean_speed(t, i)));
  }
  EXPECT_LT(above_curve, 50.0);
  EXPECT_GT(above_taper, 20e3);
  // The normal lap keeps the taper.
  const auto& tn = free_normal.trajectory;
  double normal_above = -1e30;
  for (std::size_t i = 0; i < tn.v_mps.size(); ++i) {
    const double deploy =
        engine::physics::with_quadratic_loss(p.car.alpha_k_per_w, std::max(0.0, tn.p_k_w[i]));
    normal_above = std::max(normal_above, deploy - smooth_deploy_taper_w(taper, mean_speed(tn, i)));
  }
  EXPECT_LT(normal_above, 50.0);
}

TEST(Overtake, UnderRulesWithoutOvertakeIsAnInputErrorNamingTheField) {
  LapProblem p = lap_fixtures::nominal_problem(lap_fixtures::oval_track(60.0, 25.0, 10.0));
  p.overtake = true;  // the 2014-21 rules have no Overtake curve
  const auto problems = engine::lap_problem_problems(p);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].field, "rules.mgu_k_overtake_taper");
  EXPECT_THROW(engine::validate_lap_problem(p), engine::InputError);
  const auto s = engine::solve_lap(p, engine::LapOptions{});
  EXPECT_EQ(s.status, engine::LapStatus::kInvalidInput);
}

// Straight Mode over a corner: the corner must be taken on the reduced downforce. The lap
// without zones exceeds that grip there; the lap with the zone keeps it, and the whole lap with
// the zones on the straights is faster (less drag) with a higher top speed.
TEST(ActiveAero, StraightModeSetsTheIntervalsAeroCoefficients) {
  LapProblem p = problem_2026();
  const double s_arc = 900.0, arc = 3.14159265358979 * 60.0;  // first half circle
  LapProblem corner = p;
  corner.track.straight_mode_zones = {{s_arc, s_arc + arc}};
  LapProblem straights = p;
  straights.track.straight_mode_zones = {{100.0, 800.0},
                                         {s_arc + arc + 100.0, s_arc + arc + 800.0}};
  const auto none = solve(p);
  const auto in_corner = solve(corner);
  const auto on_straights = solve(straights);
  // Lateral usage (42)/(48) at the corner's nodes on Straight-Mode downforce.
  const engine::Car& car = p.car;
  auto corner_usage = [&](const LapSolution& s) {
    double worst = 0.0;
    const auto& t = s.trajectory;
    for (std::size_t i = 0; i < t.v_mps.size(); ++i) {
      if (!(t.s_m[i] > s_arc + 15.0 && t.s_m[i] < s_arc + arc - 15.0)) continue;
      const double v = t.v_mps[i];
      const double f_lat = p.mass_kg * v * v / 60.0;
      const double f_max = engine::physics::envelope_force_n(
          car.lateral, v, p.mass_kg, car.mass_nominal_kg, car.straight_mode.downforce_factor);
      worst = std::max(worst, f_lat / f_max);
    }
    return worst;
  };
  EXPECT_GT(corner_usage(none), 1.02);
  EXPECT_LE(corner_usage(in_corner), 1.0 + 1e-6);
  EXPECT_GT(in_corner.lap_time_s, none.lap_time_s + 1e-2);
  const auto top = [](const LapSolution& s) {
    return *std::max_element(s.trajectory.v_mps.begin(), s.trajectory.v_mps.end());
  };
  EXPECT_LT(on_straights.lap_time_s, none.lap_time_s - 1e-2);
  EXPECT_GT(top(on_straights), top(none) + 1.0);
  // The schedule: intervals whose midpoint is in a zone.
  const auto schedule = engine::lap::straight_mode_schedule(straights, straights.car);
  int straight_intervals = 0;
  for (bool b : schedule) straight_intervals += b ? 1 : 0;
  EXPECT_NEAR(straight_intervals * straights.track.step_m, 1400.0, 2.0 * straights.track.step_m);
}

// Under the 2026 rules the lap closes its energy: the fuel it burns is the allocation, and at
// the DC bus the store's change is the recharge minus the deploy, the auxiliaries and the
// battery's own losses (30), (33), (37); the recharge is within 8.5 MJ, the state of energy
// within the 4 MJ window from its start value, no MGU-H energy, fuel power within 833 kW and the
// MGU-K's DC power within 350 kW.
TEST(Rules2026, EnergyClosesPerLapAtTheDcBus) {
  LapProblem p = problem_2026();
  p.battery_delta_j = -0.5e6;
  p.track.straight_mode_zones = {{100.0, 800.0}};
  const auto s = solve(p);
  const auto& e = s.energy;
  const auto& t = s.trajectory;
  const std::size_t n = t.v_mps.size();
  EXPECT_NEAR(e.fuel_j, p.fuel_j, 1e-6 * p.fuel_j);
  EXPECT_NEAR(e.battery_delta_j, p.battery_delta_j, 1e3);
  EXPECT_EQ(e.mgu_h_j, 0.0);
  EXPECT_LE(e.k_to_es_j, 8.5e6);
  double losses = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dt = (i + 1 < n ? t.t_s[i + 1] : s.lap_time_s) - t.t_s[i];
    losses += p.car.alpha_b_per_w * t.p_b_w[i] * t.p_b_w[i] * dt;
    EXPECT_LE(t.p_f_w[i], 3000e6 / 3600.0 * (1.0 + 1e-6)) << i;
    const double dc =
        engine::physics::with_quadratic_loss(p.car.alpha_k_per_w, std::max(0.0, t.p_k_w[i])) -
        dc_harvest_w(p.car, t, i);
    EXPECT_LE(std::abs(dc), 350e3 * (1.0 + 1e-6)) << i;
    EXPECT_GE(t.e_b_j[i], -1e3) << i;
    EXPECT_LE(t.e_b_j[i], 4e6 + 1e3) << i;
  }
  EXPECT_NEAR(t.e_b_j[0], p.battery_init_j, 1e-6);
  EXPECT_NEAR(e.k_to_es_j - e.es_to_k_j - e.aux_j - losses, e.battery_delta_j,
              1e-6 * (e.k_to_es_j + e.es_to_k_j));
}

// Every 2026 addition present in the data but inactive leaves a 2014-21 lap unchanged to the
// bit: a car with a Straight Mode under rules without active aero, a track with zones, an
// Overtake curve that the lap does not use, a full-throttle harvest limit above the harvest
// limit.
TEST(Rules2026, InactiveAdditionsLeaveA2021LapUnchanged) {
  LapProblem base = lap_fixtures::nominal_problem(lap_fixtures::oval_track(300.0, 40.0, 15.0));
  base.fuel_j = 0.9 * fuel_of(base);
  LapProblem with = base;
  with.car.has_straight_mode = true;
  with.car.straight_mode = {0.5, 0.5};
  with.track.straight_mode_zones = {{10.0, 250.0}};
  with.rules.mgu_k_overtake_taper = {{60.0, 120e3}, {70.0, 0.0}};
  with.rules.overtake_recharge_bonus_j = 0.5e6;
  with.rules.mgu_k_full_throttle_harvest_max_w = 120e3;  // the harvest limit itself
  const auto a = solve(base);
  const auto b = solve(with);
  EXPECT_EQ(a.lap_time_s, b.lap_time_s);
  EXPECT_EQ(a.diagnostics.iterations, b.diagnostics.iterations);
  EXPECT_EQ(a.trajectory.v_mps, b.trajectory.v_mps);
  EXPECT_EQ(a.trajectory.p_k_w, b.trajectory.p_k_w);
  EXPECT_EQ(a.energy.k_to_es_j, b.energy.k_to_es_j);
}

}  // namespace
}  // namespace pitwall
