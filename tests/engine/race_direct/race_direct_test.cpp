// The full-race problem (engine/race_direct): a run of laps in one NLP against the same laps
// solved one by one, energy closing over the race, the mass following the fuel at every
// interval, the per-lap limits holding lap by lap, and identical laps splitting into the
// single-lap optimum.
#include "engine/race_direct/race_direct.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/lap/lap_solver.hpp"
#include "engine/track/repeat_laps.hpp"
#include "tests/engine/lap/lap_fixtures.hpp"

namespace pitwall::engine {
namespace {

// A 3.4 km oval at 15 m: short enough for a few laps in one NLP in a test.
Track oval() {
  return lap_fixtures::oval_track(1500.0, 60.0, 15.0);
}

// Per lap, the nominal allocation scaled to the oval's length, less a third: the oval is mostly
// straight, where the fuel flow limit (27) caps the burn.
double fuel_per_lap_j(const Track& t) {
  return 0.65 * lap_fixtures::kNominalFuelJ * t.length_m / 5412.0;
}

DirectRaceProblem race(int laps) {
  DirectRaceProblem p;
  p.track = oval();
  p.car = lap_fixtures::f1_2021_car();
  p.car.h_lhv_j_per_kg = lap_fixtures::kLhvJPerKg;
  p.rules = lap_fixtures::f1_2021_rules();
  p.laps = laps;
  p.car_mass_kg = 752.0;
  p.fuel_load_kg = laps * fuel_per_lap_j(p.track) / p.car.h_lhv_j_per_kg;
  p.initial_battery_j = 3e6;
  p.final_battery_min_j = 1e6;
  return p;
}

DirectRaceOptions options() {
  DirectRaceOptions o;
  o.lap.max_cpu_time_s = 120.0;
  return o;
}

// The race's even split, each lap solved alone: ΔE_f and ΔE_b shared equally, the mass at each
// lap's start from the fuel before it, E_b,init chained.
double even_split_lap_by_lap_s(const DirectRaceProblem& r) {
  const double fuel = r.fuel_load_kg * r.car.h_lhv_j_per_kg / r.laps;
  const double battery = (r.final_battery_min_j - r.initial_battery_or_full_j()) / r.laps;
  double total = 0.0, e_b = r.initial_battery_or_full_j();
  for (int l = 0; l < r.laps; ++l) {
    LapProblem p;
    p.track = r.track;
    p.car = r.car;
    p.rules = r.rules;
    p.fuel_j = fuel;
    p.battery_delta_j = battery;
    p.battery_init_j = e_b;
    p.mass_kg = r.car_mass_kg + r.fuel_load_kg - l * fuel / r.car.h_lhv_j_per_kg;
    p.variant.battery_path_bounds = true;
    const LapSolution s = solve_lap(p, options().lap);
    EXPECT_TRUE(s.converged()) << s.reason;
    total += s.lap_time_s;
    e_b += battery;
  }
  return total;
}

void expect_closed_and_consistent(const DirectRaceProblem& r, const DirectRaceSolution& s) {
  ASSERT_TRUE(s.converged()) << s.reason;
  ASSERT_EQ(static_cast<int>(s.laps.size()), r.laps);
  const double h = r.car.h_lhv_j_per_kg;
  double fuel = 0.0, battery = 0.0, time = 0.0;
  for (const DirectRaceLap& lap : s.laps) {
    fuel += lap.fuel_j;
    battery += lap.battery_delta_j;
    time += lap.lap_time_s;
    // The mass at each lap's start is the car and the fuel left (13).
    EXPECT_NEAR(lap.mass_kg, r.car_mass_kg + r.fuel_load_kg - (fuel - lap.fuel_j) / h, 1e-9);
    // The per-lap MGU-K energy limits hold lap by lap.
    EXPECT_LE(lap.es_to_k_j, r.rules.es_to_k_max_per_lap_j + 1.0) << "lap " << lap.lap;
    EXPECT_LE(lap.k_to_es_j, r.rules.k_to_es_max_per_lap_j + 1.0) << "lap " << lap.lap;
  }
  // Energy closes over the race: all the fuel (36), the battery ends at its requirement (9).
  EXPECT_NEAR(fuel, (r.fuel_load_kg - r.final_fuel_min_kg) * h, 1e3);
  EXPECT_NEAR(r.initial_battery_or_full_j() + battery, r.final_battery_min_j, 1e3);
  EXPECT_NEAR(time, s.race_time_s, 1e-9);
  // The mass profile the NLP solved with is the car plus the fuel left on every interval.
  EXPECT_LT(s.mass_residual_kg, 1e-3);
  for (std::size_t i = 0; i < s.run.trajectory.e_b_j.size(); ++i) {
    EXPECT_GE(s.run.trajectory.e_b_j[i], -1e3) << "node " << i;                            // (40)
    EXPECT_LE(s.run.trajectory.e_b_j[i], r.rules.battery_window_j + 1e3) << "node " << i;  // (41)
  }
}

// A report for every Ipopt iteration of every outer iteration, in order, and one at the end of
// each outer iteration whose counts add up to the solution's.
void expect_progress_of_every_iteration(const std::vector<DirectRaceProgress>& reports,
                                        const DirectRaceSolution& s) {
  int outer = 1, within = 0, ends = 0;
  double wall = 0.0;
  for (const DirectRaceProgress& p : reports) {
    EXPECT_EQ(p.iteration, outer);
    EXPECT_GE(p.wall_time_s, wall);
    wall = p.wall_time_s;
    if (p.iteration_done) {
      ++ends;
      ++outer;
      EXPECT_GT(within, 0) << "outer iteration " << p.iteration << " reported no Ipopt iterate";
      within = 0;
      continue;
    }
    // Each run of the solve reports its starting point (Ipopt's iteration 0) and every iterate.
    EXPECT_TRUE(p.nlp_iteration == within || p.nlp_iteration == within + 1);
    within = p.nlp_iteration;
    EXPECT_TRUE(std::isfinite(p.objective_s) && p.objective_s > 0.0);
    EXPECT_GT(p.mu, 0.0);
  }
  EXPECT_EQ(ends, s.mass_iterations);
  ASSERT_FALSE(reports.empty());
  EXPECT_TRUE(reports.back().iteration_done);
  EXPECT_EQ(reports.back().nlp_iterations, s.nlp_iterations);
  EXPECT_DOUBLE_EQ(reports.back().race_time_s, s.race_time_s);
}

TEST(DirectRace, TwoAndThreeLapsAreNoSlowerThanTheEvenSplitSolvedLapByLap) {
  for (int laps : {2, 3}) {
    SCOPED_TRACE(laps);
    const DirectRaceProblem r = race(laps);
    std::vector<DirectRaceProgress> reports;
    const DirectRaceSolution s =
        solve_race_direct(r, options(), [&](const DirectRaceProgress& p) { reports.push_back(p); });
    expect_closed_and_consistent(r, s);
    expect_progress_of_every_iteration(reports, s);
    const double lap_by_lap = even_split_lap_by_lap_s(r);
    EXPECT_LE(s.race_time_s, lap_by_lap) << "direct " << s.race_time_s << " s";
    EXPECT_GT(s.race_time_s, lap_by_lap - 0.5 * laps) << "direct " << s.race_time_s << " s";
    EXPECT_GE(s.mass_iterations, 2);  // the profile moved from the even burn's and was re-solved
  }
}

TEST(DirectRace, PricingTheFuelsMassFrontLoadsItAndIsNoSlower) {
  const DirectRaceProblem r = race(3);
  const DirectRaceSolution coupled = solve_race_direct(r, options());
  DirectRaceOptions o = options();
  o.mass_coupling = false;
  const DirectRaceSolution uncoupled = solve_race_direct(r, o);
  ASSERT_TRUE(coupled.converged()) << coupled.reason;
  ASSERT_TRUE(uncoupled.converged()) << uncoupled.reason;
  // The uncoupled fixed point is a feasible point of the coupled problem (to the NLP's
  // tolerance: three laps carry 2.4 kg of fuel, so the gain is microseconds here).
  EXPECT_LE(coupled.race_time_s, uncoupled.race_time_s + 1e-5);
  // Fuel burned early lightens every later lap (Fig. 12): more in the first lap than the last.
  EXPECT_GT(coupled.laps.front().fuel_j - coupled.laps.back().fuel_j,
            uncoupled.laps.front().fuel_j - uncoupled.laps.back().fuel_j);
}

TEST(DirectRace, HoldingEachLapAtItsStartMassIsSlowerThanBurningTheFuelAsItGoes) {
  const DirectRaceProblem r = race(3);
  DirectRaceOptions o = options();
  o.mass_model = DirectRaceOptions::MassModel::kLapStart;
  const DirectRaceSolution lap_start = solve_race_direct(r, o);
  const DirectRaceSolution continuous = solve_race_direct(r, options());
  expect_closed_and_consistent(r, lap_start);
  ASSERT_TRUE(continuous.converged()) << continuous.reason;
  // Each lap carries its start mass throughout: on average half a lap's fuel more, which costs
  // dT/dm (the lap solver's sensitivity on the oval) times that, lap after lap.
  LapProblem lap = lap_fixtures::nominal_problem(oval());
  lap.fuel_j = fuel_per_lap_j(lap.track);
  lap.mass_kg = r.car_mass_kg + 0.5 * r.fuel_load_kg;
  lap.variant.battery_path_bounds = true;
  const LapSolution one = solve_lap(lap, options().lap);
  ASSERT_TRUE(one.converged()) << one.reason;
  const double expected =
      r.laps * one.sensitivities.dt_dmass_s_per_kg * 0.5 * r.fuel_load_kg / r.laps;
  const double delta = lap_start.race_time_s - continuous.race_time_s;
  // Not exactly: the fuel does not burn evenly along the lap, nor does the mass cost evenly
  // (it costs most where the car accelerates), and each model re-optimises its allocation.
  EXPECT_GT(expected, 0.0);
  EXPECT_GT(delta, 0.4 * expected) << "dT/dm " << one.sensitivities.dt_dmass_s_per_kg;
  EXPECT_LT(delta, 1.3 * expected) << "dT/dm " << one.sensitivities.dt_dmass_s_per_kg;
}

TEST(DirectRace, IdenticalLapsAtAFixedMassSplitIntoTheSingleLapOptimum) {
  // Two identical laps at one mass, battery neutral: the run is two single-lap optima.
  LapProblem lap = lap_fixtures::nominal_problem(oval());
  lap.fuel_j = fuel_per_lap_j(lap.track);
  lap.variant.battery_path_bounds = true;
  const LapSolution one = solve_lap(lap, options().lap);
  ASSERT_TRUE(one.converged()) << one.reason;

  LapProblem run = lap;
  run.track = track::repeat_laps(lap.track, 2);
  run.laps = 2;
  run.fuel_j = 2.0 * lap.fuel_j;
  const LapSolution two = solve_lap(run, options().lap);
  ASSERT_TRUE(two.converged()) << two.reason;
  ASSERT_EQ(two.lap_energy.size(), 2u);
  EXPECT_NEAR(two.lap_time_s, 2.0 * one.lap_time_s, 2e-3);
  for (const LapEnergy& e : two.lap_energy) {
    EXPECT_NEAR(e.fuel_j, lap.fuel_j, 0.01 * lap.fuel_j);
    EXPECT_NEAR(e.es_to_k_j, one.energy.es_to_k_j, 0.05e6);
  }
}

TEST(DirectRace, ThePerLapDeployLimitHoldsInEveryLap) {
  // A deploy limit that binds: the run may not spend the battery in one lap.
  DirectRaceProblem r = race(2);
  r.rules.es_to_k_max_per_lap_j = 1.0e6;
  r.initial_battery_j = 4e6;
  r.final_battery_min_j = 2.5e6;
  const DirectRaceSolution s = solve_race_direct(r, options());
  expect_closed_and_consistent(r, s);
  for (const DirectRaceLap& lap : s.laps) EXPECT_NEAR(lap.es_to_k_j, 1.0e6, 0.02e6);
}

TEST(DirectRace, APitStopHoldsTheInLapsEndAndTheOutLapsStartToThePitLaneLimit) {
  DirectRaceProblem r = race(3);
  const DirectRaceSolution no_stop = solve_race_direct(r, options());
  r.pit_in_laps = {1};
  const DirectRaceSolution s = solve_race_direct(r, options());
  expect_closed_and_consistent(r, s);
  ASSERT_TRUE(no_stop.converged()) << no_stop.reason;
  EXPECT_EQ(s.laps[0].pit, PitVariant::kInLap);
  EXPECT_EQ(s.laps[1].pit, PitVariant::kOutLap);
  EXPECT_EQ(s.laps[2].pit, PitVariant::kNone);
  const double v_pit = r.rules.pit_lane_speed_limit_mps;
  const std::size_t per_lap = r.track.size();
  double fastest_in_pit_lane = 0.0;
  for (std::size_t i = 0; i < s.run.trajectory.v_mps.size(); ++i) {
    const std::size_t lap = i / per_lap;
    const double at = r.track.s_m[i % per_lap];
    if ((lap == 0 && at >= r.track.pit_entry_m) || (lap == 1 && at <= r.track.pit_exit_m))
      fastest_in_pit_lane = std::max(fastest_in_pit_lane, s.run.trajectory.v_mps[i]);
  }
  EXPECT_LE(fastest_in_pit_lane, v_pit + 1e-6);
  EXPECT_GT(fastest_in_pit_lane, 0.9 * v_pit);  // the limit binds: the car runs at it
  // A stop costs seconds (the pit lane at 80 km/h), and the other lap is no slower for it.
  EXPECT_GT(s.race_time_s, no_stop.race_time_s + 5.0);
  EXPECT_LE(s.laps[2].lap_time_s, no_stop.laps[2].lap_time_s + 0.05);
}

TEST(DirectRace, BadInputNamesTheFieldAndTheLimit) {
  DirectRaceProblem r = race(2);
  r.laps = 0;
  r.fuel_load_kg = -1.0;
  r.final_battery_min_j = 9e6;
  r.pit_in_laps = {2};
  const DirectRaceSolution s = solve_race_direct(r);
  EXPECT_EQ(s.status, LapStatus::kInvalidInput);
  std::vector<std::string> fields;
  for (const FieldProblem& p : s.input_problems) fields.push_back(p.field);
  for (const char* f : {"laps", "fuel_load_kg", "final_battery_min_j", "pit_in_laps[0]"})
    EXPECT_NE(std::find(fields.begin(), fields.end(), f), fields.end()) << f;
}

TEST(RepeatLaps, LapsFollowOneAnotherWithTheirOwnZones) {
  Track lap = oval();
  lap.straight_mode_zones = {{100.0, 900.0}, {lap.length_m - 200.0, 300.0}};  // one across s = 0
  const Track run = track::repeat_laps(lap, 3);
  ASSERT_EQ(run.size(), 3 * lap.size());
  EXPECT_DOUBLE_EQ(run.length_m, 3 * lap.length_m);
  for (std::size_t i = 0; i < run.size(); ++i) {
    EXPECT_NEAR(run.s_m[i], static_cast<double>(i) * lap.step_m, 1e-9);
    EXPECT_EQ(run.curvature_per_m[i], lap.curvature_per_m[i % lap.size()]);
  }
  for (int l = 0; l < 3; ++l) {
    const double o = l * lap.length_m;
    for (double s : {50.0, 150.0, 950.0, lap.length_m - 100.0, 250.0, 350.0})
      EXPECT_EQ(run.in_straight_mode_zone(o + s), lap.in_straight_mode_zone(s)) << l << " " << s;
  }
}

}  // namespace
}  // namespace pitwall::engine
