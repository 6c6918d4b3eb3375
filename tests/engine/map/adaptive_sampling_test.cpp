// Adaptive sampling of a map's data (engine/map/adaptive_sampling.hpp) against the synthetic
// surface as the lap solver: where it samples, that it is deterministic, what it refuses.
#include "engine/map/adaptive_sampling.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <cstdint>
#include <string>

#include "engine/map/synthetic.hpp"
#include "engine/model/error.hpp"

namespace pitwall::engine {
namespace {

constexpr double kMJ = 1e6;

const SyntheticSurface& surface() {
  static const SyntheticSurface s;
  return s;
}

// A box like the synthetic grids' (0.80-1.10 of nominal fuel, the kink at ~1.04), with a small
// budget: a few rounds of a committee of two, well under a second of fitting per round.
AdaptiveOptions small_options() {
  AdaptiveOptions o;
  AdaptiveDesign& d = o.design;
  const double nominal = surface().nominal_fuel_j;
  d.fuel_j = {0.80 * nominal, 1.10 * nominal};
  d.battery_delta_j = {-2 * kMJ, 2 * kMJ};
  d.mass_kg = {700.0, 800.0};
  d.battery_fuel_j = {nominal};
  d.battery_mass_kg = {750.0};
  d.battery_set_delta_j = {-2 * kMJ, 2 * kMJ};
  d.battery_init_j = {0.0, surface().battery_max_j};
  d.battery_window_j = surface().battery_max_j;
  d.initial_nominal = 60;
  d.initial_battery = 16;
  d.batch_nominal = 24;
  d.batch_battery = 4;
  d.committee = 2;
  d.candidates = 1500;
  o.target_rmse_s = 1e-6;  // unreachable: the budget stops the loop
  o.max_solves = 160;
  return o;
}

// The synthetic surface as the solver: nominal points by T_nom, battery-limit points by T_lap.
std::vector<MapPoint> oracle(const std::vector<SamplePoint>& batch) {
  std::vector<MapPoint> out;
  for (const SamplePoint& s : batch) {
    MapPoint p;
    p.fuel_j = s.input.fuel_j;
    p.battery_delta_j = s.input.battery_delta_j;
    p.mass_kg = s.input.mass_kg;
    p.battery_init_j = s.input.battery_init_j;
    p.nominal = s.nominal;
    p.lap_time_s = s.nominal ? surface().nominal_s(p.fuel_j, p.battery_delta_j, p.mass_kg)
                             : surface().lap_time_s(s.input);
    out.push_back(p);
  }
  return out;
}

const AdaptiveResult& small_run() {
  static const AdaptiveResult r = run_adaptive_sampling(small_options(), oracle);
  return r;
}

TEST(AdaptiveSampling, HaltonDesignIsDeterministicInTheBoxAndSeeded) {
  const DesignBox box{{0.0, -1.0, 10.0}, {1.0, 1.0, 20.0}};
  const auto a = halton_design(box, 200, 0, 7);
  const auto b = halton_design(box, 200, 0, 7);
  const auto c = halton_design(box, 200, 0, 8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  for (const auto& x : a)
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(x[k], box.lo[k]);
      EXPECT_LE(x[k], box.hi[k]);
    }
  // Space-filling: every one of the 8 octants holds about an eighth of the points.
  int octants[8] = {};
  for (const auto& x : a)
    ++octants[(x[0] > 0.5 ? 1 : 0) + (x[1] > 0.0 ? 2 : 0) + (x[2] > 15.0 ? 4 : 0)];
  for (int n : octants) EXPECT_NEAR(n, 25, 4);
}

// ... and reaches both edges of E_b,init, so that the map's range holds a race from a full (or an
// empty) store.
TEST(AdaptiveSampling, BatteryDesignStaysInTheWindow) {
  const AdaptiveOptions o = small_options();
  int battery = 0;
  double init_lo = 1e300, init_hi = -1e300;
  for (const SamplePoint& s : initial_design(o.design)) {
    if (s.nominal) continue;
    ++battery;
    init_lo = std::min(init_lo, s.input.battery_init_j);
    init_hi = std::max(init_hi, s.input.battery_init_j);
    const double end = s.input.battery_init_j + s.input.battery_delta_j;
    EXPECT_GE(end, 0.0);
    EXPECT_LE(end, o.design.battery_window_j);
    EXPECT_LE(s.input.battery_init_j, o.design.battery_window_j);
    EXPECT_EQ(s.input.fuel_j, o.design.battery_fuel_j[0]);
  }
  EXPECT_EQ(battery, o.design.initial_battery);
  EXPECT_EQ(init_lo, o.design.battery_init_j.min);
  EXPECT_EQ(init_hi, o.design.battery_init_j.max);
}

TEST(AdaptiveSampling, TwoRunsChooseTheSamePoints) {
  const AdaptiveResult& a = small_run();
  const AdaptiveResult b = run_adaptive_sampling(small_options(), oracle);
  ASSERT_EQ(a.chosen.size(), b.chosen.size());
  for (std::size_t i = 0; i < a.chosen.size(); ++i) {
    EXPECT_EQ(a.chosen[i].index, static_cast<std::int64_t>(i));
    EXPECT_EQ(a.chosen[i].nominal, b.chosen[i].nominal);
    EXPECT_EQ(a.chosen[i].input.vector(), b.chosen[i].input.vector()) << "point " << i;
  }
  ASSERT_EQ(a.rounds.size(), b.rounds.size());
  EXPECT_EQ(a.rounds.back().estimate_s, b.rounds.back().estimate_s);
  EXPECT_EQ(a.stop, AdaptiveStop::kBudgetSpent);
  EXPECT_EQ(a.chosen.size(), 160u);
  EXPECT_GE(a.rounds.size(), 4u);
}

TEST(AdaptiveSampling, ALargerBudgetContinuesTheSameSequence) {
  AdaptiveOptions o = small_options();
  o.max_solves = 120;  // the initial 76, one full round of 24 (2 lines + 4), then a cut one
  const AdaptiveResult shorter = run_adaptive_sampling(o, oracle);
  const AdaptiveResult& longer = small_run();
  ASSERT_EQ(shorter.chosen.size(), 120u);
  for (std::size_t i = 0; i < shorter.chosen.size(); ++i)
    EXPECT_EQ(shorter.chosen[i].input.vector(), longer.chosen[i].input.vector()) << "point " << i;
}

// Where the surface curves - its kink in ΔE_f - the committee disagrees, so the rounds put more
// points there, per unit of ΔE_f, than on the smooth falling branch away from it.
TEST(AdaptiveSampling, RoundsSampleTheKinkDenserThanTheFlatPart) {
  const AdaptiveResult& r = small_run();
  const AdaptiveOptions o = small_options();
  const double band = 0.03 * surface().nominal_fuel_j;  // ±2.25 MJ about the kink
  int near = 0, flat = 0;
  double flat_width = 0.0;
  const auto initial =
      static_cast<std::size_t>(o.design.initial_nominal + o.design.initial_battery);
  for (std::size_t i = initial; i < r.chosen.size(); ++i) {
    const SamplePoint& s = r.chosen[i];
    if (!s.nominal) continue;
    const double kink = surface().kink_fuel_j(s.input.battery_delta_j, s.input.mass_kg);
    const double d = s.input.fuel_j - kink;
    if (std::abs(d) <= band) ++near;
    if (d < -2 * band) ++flat;
  }
  // The flat part: from the box's low end to 2 bands below a typical kink.
  flat_width = surface().kink_fuel_j(0.0, 750.0) - 2 * band - o.design.fuel_j.min;
  const double near_density = near / (2 * band);
  const double flat_density = flat / flat_width;
  EXPECT_GT(near_density, 3.0 * flat_density) << near << " near the kink, " << flat << " flat";
}

// An oracle that stores the points far up the rising branch unsolved, as a build's line stop
// does.
std::vector<MapPoint> skipping(const std::vector<SamplePoint>& batch) {
  auto out = oracle(batch);
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const MapInput& in = batch[i].input;
    if (batch[i].nominal &&
        in.fuel_j > surface().kink_fuel_j(in.battery_delta_j, in.mass_kg) + 1.5 * kMJ) {
      out[i].ok = false;
      out[i].skipped = true;
    }
  }
  return out;
}

// Points a build stores without a solve (a line skipped up the rising branch) cost none of the
// budget: the loop goes on choosing until `max_solves` points were solved.
TEST(AdaptiveSampling, SkippedPointsDoNotSpendTheBudget) {
  const AdaptiveResult r = run_adaptive_sampling(small_options(), skipping);
  int solved = 0, skipped = 0;
  for (const MapPoint& p : r.points) (p.solved() ? solved : skipped) += 1;
  EXPECT_GT(skipped, 0);
  EXPECT_EQ(solved, 160);
  EXPECT_EQ(r.rounds.back().solves, 160);
  EXPECT_EQ(r.rounds.back().chosen, static_cast<int>(r.chosen.size()));
  EXPECT_EQ(r.stop, AdaptiveStop::kBudgetSpent);
}

// With points that cost no solve, too, what a smaller budget chooses is a prefix of what a larger
// one chooses, so a build resumed with a smaller budget than it ran with replays its own stored
// points (and stops), and a larger one continues them.
TEST(AdaptiveSampling, ASmallerBudgetChoosesAPrefixWhereSkippedPointsCostNothing) {
  const AdaptiveResult longer = run_adaptive_sampling(small_options(), skipping);
  for (const int budget : {70, 100, 130}) {
    AdaptiveOptions o = small_options();
    o.max_solves = budget;
    const AdaptiveResult shorter = run_adaptive_sampling(o, skipping);
    int solved = 0;
    for (const MapPoint& p : shorter.points) solved += p.solved() ? 1 : 0;
    EXPECT_EQ(solved, budget);
    ASSERT_LE(shorter.chosen.size(), longer.chosen.size()) << "budget " << budget;
    for (std::size_t i = 0; i < shorter.chosen.size(); ++i)
      ASSERT_EQ(shorter.chosen[i].input.vector(), longer.chosen[i].input.vector())
          << "budget " << budget << ", point " << i;
  }
}

// The nominal design is lines: every point of a line shares ΔE_b and m, ascending in ΔE_f.
TEST(AdaptiveSampling, NominalPointsComeAsLinesAscendingInFuel) {
  const AdaptiveResult& r = small_run();
  const AdaptiveOptions o = small_options();
  std::size_t i = 0;
  int lines = 0;
  while (i < r.chosen.size()) {
    if (!r.chosen[i].nominal) {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < r.chosen.size() && r.chosen[j].nominal &&
           r.chosen[j].input.battery_delta_j == r.chosen[i].input.battery_delta_j &&
           r.chosen[j].input.mass_kg == r.chosen[i].input.mass_kg) {
      EXPECT_GT(r.chosen[j].input.fuel_j, r.chosen[j - 1].input.fuel_j) << "point " << j;
      ++j;
    }
    EXPECT_LE(j - i, static_cast<std::size_t>(o.design.line_points));
    ++lines;
    i = j;
  }
  EXPECT_GE(lines, o.design.initial_nominal / o.design.line_points + 3);
}

TEST(AdaptiveSampling, OptionsOutOfRangeAreRefusedNamingTheField) {
  const auto field_of = [](const AdaptiveOptions& o) {
    try {
      run_adaptive_sampling(o, oracle);
    } catch (const InputError& e) {
      return e.problems().front().field + " | " + e.problems().front().limit;
    }
    return std::string("accepted");
  };
  AdaptiveOptions o = small_options();
  o.design.committee = 1;
  EXPECT_EQ(field_of(o), "design.committee | 2 <= design.committee <= 16");
  o = small_options();
  o.target_rmse_s = 0.0;
  EXPECT_EQ(field_of(o), "target_rmse_s | 0 < target_rmse_s <= 10");
  o = small_options();
  o.max_solves = 0;
  EXPECT_EQ(field_of(o), "max_solves | 1 <= max_solves <= 100000");
  o = small_options();
  o.design.fuel_j = {80e6, 70e6};
  EXPECT_EQ(field_of(o), "design.fuel_j | min < max");
}

}  // namespace
}  // namespace pitwall::engine
