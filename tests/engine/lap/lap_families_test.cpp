// The lap NLP's constraint families (engine/lap/lap_families.hpp): the layout, its key, the remap
// of multipliers and the row bounds are generated from the family table; and the deploy taper
// family, on a real lap under a taper, holds and binds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "engine/lap/lap_families.hpp"
#include "engine/lap/lap_nlp.hpp"
#include "engine/lap/lap_setup.hpp"
#include "engine/lap/lap_solver.hpp"
#include "engine/model/physics.hpp"
#include "tests/engine/lap/lap_fixtures.hpp"

namespace pitwall {
namespace {

using engine::LapProblem;
using engine::RowExtent;
using engine::lap::descriptor;
using engine::lap::Family;
using engine::lap::kFamilyCount;
using engine::lap::LayoutRows;
using engine::lap::make_layout;
using engine::lap::NlpLayout;

LayoutRows all_families(bool battery_states) {
  LayoutRows rows;
  rows.has.fill(true);
  rows.battery_states = battery_states;
  return rows;
}

TEST(LapFamilies, LayoutGivesEachFamilyItsRowsInTableOrder) {
  const int nodes = 7;
  for (bool states : {false, true}) {
    const NlpLayout l = make_layout(nodes, all_families(states));
    int per_interval = 0, per_lap = 0;
    std::set<int> rows;
    for (int f = 0; f < kFamilyCount; ++f) {
      const Family family = static_cast<Family>(f);
      ASSERT_TRUE(l.has(family)) << descriptor(family).name;
      const int count = descriptor(family).extent == RowExtent::kPerProblem ? 1 : nodes;
      (count == 1 ? per_lap : per_interval) += 1;
      for (int i = 0; i < count; ++i) {
        const int r = l.row(family, i);
        EXPECT_TRUE(rows.insert(r).second) << "row " << r << " taken twice";
        int interval = -2;
        EXPECT_EQ(l.family_of_row(r, &interval), family) << "row " << r;
        EXPECT_EQ(interval, count == 1 ? -1 : i);
      }
    }
    EXPECT_EQ(l.rows_per_interval, per_interval);
    EXPECT_EQ(l.m, nodes * per_interval + per_lap);
    EXPECT_EQ(static_cast<int>(rows.size()), l.m);
    EXPECT_EQ(l.vars_per_node, states ? 7 : 6);
  }
}

TEST(LapFamilies, EveryFamilyChangesTheWarmStartKeyAndRemapKeepsTheShared) {
  const int nodes = 5;
  const LayoutRows all = all_families(false);
  const NlpLayout full = make_layout(nodes, all);
  std::vector<double> values(static_cast<std::size_t>(full.m));
  for (int r = 0; r < full.m; ++r) values[r] = 1.0 + r;
  for (int f = 0; f < kFamilyCount; ++f) {
    const Family family = static_cast<Family>(f);
    LayoutRows without = all;
    without[family] = false;
    const NlpLayout l = make_layout(nodes, without);
    EXPECT_NE(l.key(), full.key()) << descriptor(family).name;
    EXPECT_FALSE(l.has(family));
    // full -> without: every other family's rows keep their values.
    const auto down = engine::lap::remap_row_values(values, full, l);
    for (int g = 0; g < kFamilyCount; ++g) {
      const Family other = static_cast<Family>(g);
      if (other == family) continue;
      const int count = descriptor(other).extent == RowExtent::kPerProblem ? 1 : nodes;
      for (int i = 0; i < count; ++i)
        EXPECT_EQ(down[l.row(other, i)], values[full.row(other, i)]) << descriptor(other).name;
    }
    // without -> full: the missing family's rows start at 0.
    const auto up = engine::lap::remap_row_values(down, l, full);
    const int count = descriptor(family).extent == RowExtent::kPerProblem ? 1 : nodes;
    for (int i = 0; i < count; ++i) EXPECT_EQ(up[full.row(family, i)], 0.0);
  }
}

// The row bounds build_setup writes are the descriptors' bounds, row by row.
TEST(LapFamilies, RowBoundsComeFromTheDescriptors) {
  LapProblem p = lap_fixtures::nominal_problem(lap_fixtures::oval_track(60.0, 25.0, 10.0));
  p.variant.battery_path_bounds = true;
  p.rules.mgu_k_limit_point = engine::PowerMeasurePoint::kDc;
  p.rules.mgu_k_deploy_taper = {{30.0, 120e3}, {45.0, 0.0}};
  const auto limits = engine::lap::power_limits(p.car, p.rules);
  const auto data = engine::lap::build_problem_data(p, p.car, limits);
  std::vector<signed char> regime(p.track.size(), engine::lap::kRegimeNotBraking);
  regime[3] = engine::lap::kRegimeBraking;
  const auto setup = engine::lap::build_setup(p, p.car, limits, data, engine::LapOptions{}, regime);
  const NlpLayout& l = setup.layout;
  ASSERT_TRUE(l.has(Family::kDeployTaper));
  ASSERT_TRUE(l.has(Family::kBrakeBalance));
  const engine::lap::FamilyContext fc{.problem = &p,
                                      .limits = &limits,
                                      .regime = &regime,
                                      .energy_unit_j = data.sc.e_j,
                                      .nodes = l.nodes};
  for (int r = 0; r < l.m; ++r) {
    int interval = 0;
    const Family f = l.family_of_row(r, &interval);
    const auto b = descriptor(f).bounds(fc, interval, 0);
    EXPECT_EQ(setup.g_l[r], b.lo) << descriptor(f).name << " interval " << interval;
    EXPECT_EQ(setup.g_u[r], b.hi) << descriptor(f).name << " interval " << interval;
  }
  // (55) binds only on the braking interval; the last battery state row ends at E_b,init +
  // Delta E_b.
  EXPECT_EQ(setup.g_l[l.row(Family::kBrakeBalance, 3)], 0.0);
  EXPECT_LT(setup.g_l[l.row(Family::kBrakeBalance, 4)], -1.0);
  EXPECT_DOUBLE_EQ(-setup.g_l[l.row(Family::kBatteryState, l.nodes - 1)] * data.sc.e_j,
                   p.battery_init_j + p.battery_delta_j);
}

TEST(SmoothDeployTaper, FollowsTheTableWithinItsCornerBound) {
  engine::Regulations r;
  r.mgu_k_deploy_taper = {{290.0 / 3.6, 350e3}, {340.0 / 3.6, 100e3}, {345.0 / 3.6, 0.0}};
  const double w = engine::lap::kDeployTaperSmoothingMps;
  const auto t = engine::physics::smooth_deploy_taper(r, w);
  ASSERT_EQ(t.hinges.size(), 3u);
  double max_change = 0.0;
  for (const auto& h : t.hinges)
    max_change = std::max(max_change, std::abs(h.slope_change_w_per_mps));
  for (double v = 60.0; v < 110.0; v += 0.01) {
    const double table = engine::physics::deploy_taper_limit_w(r, v);
    const double smooth = engine::physics::smooth_deploy_taper_w(t, v);
    EXPECT_LE(std::abs(smooth - table), w * std::log(2.0) * max_change + 1e-6) << "v " << v;
    // Two corner widths times ten away from every corner the two agree to a watt.
    bool far = true;
    for (const auto& h : t.hinges) far = far && std::abs(v - h.v_mps) > 20.0 * w;
    if (far) {
      EXPECT_NEAR(smooth, table, 1.0) << "v " << v;
    }
  }
}

// A real lap under a taper: the 2026 rules' kind of limit, placed where the default Sakhir lap
// is fast, must hold on every interval (to the solver's tolerance) and bind: the lap is slower
// than without it and deploys less on the straights.
TEST(DeployTaperFamily, HoldsAndBindsOnARealLap) {
  LapProblem p = lap_fixtures::nominal_problem(lap_fixtures::sakhir_track(10.0));
  engine::LapOptions o;
  const auto free_lap = engine::solve_lap(p, o);
  ASSERT_TRUE(free_lap.converged()) << free_lap.reason;
  const auto& v_free = free_lap.trajectory.v_mps;
  const double v_top = *std::max_element(v_free.begin(), v_free.end());
  // Full deploy to 40 m/s below the top speed, none from 10 m/s below it.
  p.rules.mgu_k_deploy_taper = {{v_top - 40.0, p.rules.mgu_k_power_max_w}, {v_top - 10.0, 0.0}};
  const auto tapered = engine::solve_lap(p, o);
  ASSERT_TRUE(tapered.converged()) << tapered.reason;
  EXPECT_GT(tapered.lap_time_s, free_lap.lap_time_s + 1e-3);
  const auto taper =
      engine::physics::smooth_deploy_taper(p.rules, engine::lap::kDeployTaperSmoothingMps);
  const auto& tr = tapered.trajectory;
  const int n = static_cast<int>(tr.v_mps.size());
  double worst = -1e30, deploy_fast = 0.0;
  for (int i = 0; i < n; ++i) {
    const double v_mean = 0.5 * (tr.v_mps[i] + tr.v_mps[(i + 1) % n]);
    const double deploy = std::max(0.0, tr.p_k_w[i]);
    worst = std::max(worst, deploy - engine::physics::smooth_deploy_taper_w(taper, v_mean));
    if (v_mean > v_top - 10.0) deploy_fast += deploy;
  }
  EXPECT_LT(worst, 50.0) << "W above the taper";  // the mechanical limit: shaft power
  // Where the taper ends, the untapered lap deploys; the tapered one only within the smooth
  // corner's few hundred watts.
  const auto& fr = free_lap.trajectory;
  const int nf = static_cast<int>(fr.v_mps.size());
  double free_fast = 0.0;
  for (int i = 0; i < nf; ++i)
    if (0.5 * (fr.v_mps[i] + fr.v_mps[(i + 1) % nf]) > v_top - 10.0)
      free_fast += std::max(0.0, fr.p_k_w[i]);
  EXPECT_GT(free_fast, 1e5);
  EXPECT_LT(deploy_fast, 0.05 * free_fast);
}

}  // namespace
}  // namespace pitwall
