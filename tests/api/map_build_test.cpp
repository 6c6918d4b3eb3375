// Map builds end to end with real worker processes (the pitwall binary) and real lap solves on
// the built-in Bahrain track: every grid point is stored with its status, a build resumes
// without solving a stored point again (also after SIGKILL), shards merge into the whole.
#include <gtest/gtest.h>

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "api/lap_json.hpp"
#include "api/map_build.hpp"
#include "api/map_grid.hpp"
#include "api/rising_branch_stop.hpp"
#include "storage/map_build_store.hpp"

namespace pitwall::api {
namespace {

namespace fs = std::filesystem;

class MapBuildTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("pitwall-mapbuild-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    ::setenv("PITWALL_CACHE_DIR", (dir_ / "cache").c_str(), 1);
    std::ofstream(dir_ / "grid.json") << R"({
      "name": "test",
      "nominal": {"fuel_mj": [76, 80, 84], "battery_delta_mj": [0], "mass_kg": [800]},
      "battery": {"fuel_mj": [80], "battery_delta_mj": [1], "mass_kg": [800],
                  "battery_init_mj": [1, 3.5]}})";
  }
  void TearDown() override { fs::remove_all(dir_); }

  MapBuildRequest request(const std::string& db) const {
    MapBuildRequest r;
    r.inputs.grid = (dir_ / "grid.json").string();
    r.jobs = 2;
    r.db_path = (dir_ / db).string();
    r.worker_command = {PITWALL_CLI_PATH, "worker"};
    return r;
  }
  // Every solved point converged: a build whose solves all fail must not pass for a
  // complete one.
  static void expect_solved(const std::vector<storage::MapPointRecord>& points) {
    for (const auto& p : points) {
      if (p.status == "inadmissible") continue;
      EXPECT_EQ(p.status, "optimal") << "point " << p.index << ": " << p.reason;
      EXPECT_TRUE(p.lap_time_s.has_value());
    }
  }
  std::vector<storage::MapPointRecord> stored(const std::string& db) const {
    const auto in = resolve_map_inputs(request(db).inputs);
    storage::MapBuildStore store((dir_ / db).string(), in.id, in.inputs.dump());
    EXPECT_EQ(store.integrity_check(), "ok");
    return store.points();
  }
  fs::path dir_;
};

TEST_F(MapBuildTest, EveryPointIsStoredWithItsStatus) {
  const auto report = build_map_points(request("a.db"), [](const MapBuildProgress&) {});
  EXPECT_TRUE(report.document["complete"].get<bool>());
  const auto points = stored("a.db");
  ASSERT_EQ(points.size(), 5u);
  // The lap solver converges on the nominal points, and more fuel is faster on the falling
  // branch.
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(points[i].status, "optimal") << points[i].reason;
    ASSERT_TRUE(points[i].lap_time_s.has_value());
  }
  EXPECT_GT(*points[0].lap_time_s, *points[1].lap_time_s);
  // E_b,init 3.5 MJ + 1 MJ charge leaves the 4 MJ window: inadmissible, not solved.
  EXPECT_EQ(points[4].status, "inadmissible");
  EXPECT_EQ(points[4].iterations, 0);
  EXPECT_EQ(points[3].dataset, "battery");
  // Every converged point is stored with the lap solver's sensitivities, and they are the slopes
  // of the stored lap times: on the falling branch the lap time is convex in ΔE_f, so a secant's
  // slope lies between the tangent slopes dT/dΔE_f at its ends (to the multipliers' 2.6 %
  // accuracy against finite differences); more battery charge and more mass cost time.
  for (int i = 0; i < 4; ++i) {
    ASSERT_EQ(points[i].status, "optimal") << points[i].reason;
    ASSERT_TRUE(points[i].dt_dfuel_s_per_j && points[i].dt_dbattery_s_per_j &&
                points[i].dt_dmass_s_per_kg)
        << "point " << i;
    EXPECT_LT(*points[i].dt_dfuel_s_per_j, 0.0);
    EXPECT_GT(*points[i].dt_dbattery_s_per_j, 0.0);
    EXPECT_GT(*points[i].dt_dmass_s_per_kg, 0.0);
  }
  for (int i = 0; i + 1 < 3; ++i) {
    const double secant = (*points[i + 1].lap_time_s - *points[i].lap_time_s) /
                          (points[i + 1].fuel_j - points[i].fuel_j);
    EXPECT_LE(*points[i].dt_dfuel_s_per_j * 1.026, secant) << "secant " << i;
    EXPECT_GE(*points[i + 1].dt_dfuel_s_per_j * 0.974, secant) << "secant " << i;
  }
  EXPECT_FALSE(points[4].dt_dfuel_s_per_j.has_value());  // inadmissible: not solved
}

TEST_F(MapBuildTest, ResumeSolvesNothingTwice) {
  // Stop after the first solved point.
  std::size_t solved = 0;
  build_map_points(
      request("b.db"), [&](const MapBuildProgress& p) { solved = p.done; },
      [&] { return solved >= 1; });
  const auto partial = stored("b.db");
  ASSERT_GE(partial.size(), 2u);  // one solved + the inadmissible one
  ASSERT_LT(partial.size(), 5u);
  const auto report = build_map_points(request("b.db"), [](const MapBuildProgress&) {});
  EXPECT_EQ(report.document["points_solved"].get<std::size_t>(), 5u - partial.size());
  const auto all = stored("b.db");
  ASSERT_EQ(all.size(), 5u);
  expect_solved(all);
  for (const auto& p : partial) {
    EXPECT_EQ(all[static_cast<std::size_t>(p.index)].lap_time_s, p.lap_time_s);
  }
}

// The build runs in a child process that, once its first point is solved and stored, blocks in
// its progress callback (so nothing more is stored) and says so; then it is SIGKILLed with its
// workers. So the kill always comes after a solved point was stored and before the last one,
// however loaded the machine is, and the resumed run must solve only the rest and end with the
// points of an uninterrupted build.
TEST_F(MapBuildTest, SigkilledBuildResumesWithNoLostPoint) {
  build_map_points(request("whole.db"), [](const MapBuildProgress&) {});
  const auto whole = stored("whole.db");
  ASSERT_EQ(whole.size(), 5u);

  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::setpgid(0, 0);  // its workers join the group, and die with it
    ::close(ready[0]);
    auto r = request("k.db");
    r.jobs = 1;
    try {
      build_map_points(r, [&](const MapBuildProgress& p) {
        if (p.done < 1) return;
        const char stored_one = 1;
        if (::write(ready[1], &stored_one, 1) != 1) _exit(126);
        for (;;) ::pause();
      });
    } catch (...) {
    }
    _exit(127);  // the build ended without solving a point
  }
  ::setpgid(child, child);
  ::close(ready[1]);
  pollfd p{ready[0], POLLIN, 0};
  char byte = 0;
  const bool one_stored = ::poll(&p, 1, 300'000) == 1 && ::read(ready[0], &byte, 1) == 1;
  ::close(ready[0]);
  ::kill(-child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(one_stored) << "the build stored no solved point (exit status " << status << ")";
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;

  const auto before = stored("k.db");
  const auto solved_before = std::count_if(before.begin(), before.end(),
                                           [](const auto& r) { return r.status == "optimal"; });
  ASSERT_GE(solved_before, 1);
  ASSERT_LT(before.size(), 5u);

  const auto report = build_map_points(request("k.db"), [](const MapBuildProgress&) {});
  EXPECT_TRUE(report.document["complete"].get<bool>());
  // Only what was not stored is solved again.
  EXPECT_EQ(report.document["points_solved"].get<std::size_t>(), 5u - before.size());
  EXPECT_EQ(report.document["points_stored_before"].get<std::size_t>() +
                report.document["points_inadmissible"].get<std::size_t>(),
            before.size());
  const auto after = stored("k.db");
  ASSERT_EQ(after.size(), 5u);
  expect_solved(after);
  for (const auto& r : before) {
    const auto& again = after[static_cast<std::size_t>(r.index)];
    EXPECT_EQ(again.lap_time_s, r.lap_time_s) << "point " << r.index << " was solved again";
    EXPECT_EQ(again.solve_time_s, r.solve_time_s) << "point " << r.index << " was solved again";
  }
  // The same points as the uninterrupted build. A point solved after the resume starts its chain
  // without the warm start of the point before it; measured, it ends 1.4e-10 s from the
  // uninterrupted build's, and 1e-6 s is still far below the lap-time steps between neighbouring
  // grid points.
  for (std::size_t i = 0; i < after.size(); ++i) {
    EXPECT_EQ(after[i].status, whole[i].status) << "point " << i;
    ASSERT_EQ(after[i].lap_time_s.has_value(), whole[i].lap_time_s.has_value()) << "point " << i;
    if (after[i].lap_time_s) {
      EXPECT_NEAR(*after[i].lap_time_s, *whole[i].lap_time_s, 1e-6) << "point " << i;
    }
  }
}

TEST_F(MapBuildTest, ShardsMergeIntoTheWholeBuild) {
  for (std::size_t k = 1; k <= 2; ++k) {
    auto r = request("s" + std::to_string(k) + ".db");
    r.shard = Shard{k, 2};
    r.jobs = 1;
    build_map_points(r, [](const MapBuildProgress&) {});
  }
  const auto s1 = stored("s1.db"), s2 = stored("s2.db");
  EXPECT_EQ(s1.size() + s2.size(), 5u);
  const auto in = resolve_map_inputs(request("m.db").inputs);
  EXPECT_EQ(merge_build_shard(in, (dir_ / "m.db").string(), (dir_ / "s1.db").string()), s1.size());
  EXPECT_EQ(merge_build_shard(in, (dir_ / "m.db").string(), (dir_ / "s2.db").string()), s2.size());
  EXPECT_EQ(stored("m.db").size(), 5u);
  expect_solved(stored("m.db"));
}

// A battery-limit line is answered by one nominal solve where the bounds stay inactive
// (engine/lap/battery_bounds.hpp, Fig. 6: +1 MJ from 1 MJ never reaches a bound), and solved
// with the bounds where one binds (from 3 MJ the path reaches the 4 MJ top and is slower).
TEST_F(MapBuildTest, BatteryLinesSolveOnlyWhereABoundBinds) {
  std::ofstream(dir_ / "battery.json") << R"({"name": "battery-line",
      "nominal": {"fuel_mj": [80], "battery_delta_mj": [0], "mass_kg": [800]},
      "battery": {"fuel_mj": [80], "battery_delta_mj": [1], "mass_kg": [800],
                  "battery_init_mj": [1, 3]}})";
  auto r = request("line.db");
  r.inputs.grid = (dir_ / "battery.json").string();
  build_map_points(r, [](const MapBuildProgress&) {});
  const auto in = resolve_map_inputs(r.inputs);
  ASSERT_EQ(in.grid.chains.size(), 2u);  // the nominal point, and one line along E_b,init
  EXPECT_EQ(in.grid.chains[1].points.size(), 2u);
  storage::MapBuildStore store(r.db_path, in.id, in.inputs.dump());
  const auto points = store.points();
  ASSERT_EQ(points.size(), 3u);
  expect_solved(points);
  EXPECT_NE(points[1].reason.find("inactive"), std::string::npos) << points[1].reason;
  EXPECT_GT(points[1].iterations, 0);  // the nominal solve is counted with its first point
  EXPECT_EQ(points[2].reason.find("inactive"), std::string::npos) << points[2].reason;
  EXPECT_GT(*points[2].lap_time_s, *points[1].lap_time_s + 0.01);
}

engine::LapSolution outcome(engine::LapStatus status, double dt_dfuel_s_per_mj) {
  engine::LapSolution s;
  s.status = status;
  s.sensitivities.dt_dfuel_s_per_j = dt_dfuel_s_per_mj * 1e-6;
  return s;
}

// Map points are solved like single laps; inputs of maps built while the solver had a
// far-rising regime search (its "regime_search_weight_s" and "regime_search_min_gap_s") still
// read, the keys ignored, and new inputs do not write them.
TEST_F(MapBuildTest, InputsOfBuildsWithTheRetiredRegimeSearchStillRead) {
  const auto in = resolve_map_inputs(request("r.db").inputs);
  EXPECT_EQ(in.options.max_iterations, 250);
  EXPECT_FALSE(in.inputs.at("options").contains("regime_search_weight_s"));
  auto old = in.inputs.at("options");
  old["regime_search_weight_s"] = 1e-3;
  old["regime_search_min_gap_s"] = 0.25;
  EXPECT_EQ(to_json(lap_options_from_json(old, "t")), in.inputs.at("options"));
  old["regime_search_weight_s"] = 2.0;  // still range-checked: [0, 1]
  EXPECT_THROW(lap_options_from_json(old, "t"), engine::InputError);
}

// A map build stores the point after a line's first lap that prices fuel above 1 / P_f,max as
// its tangent bound, unsolved, and skips the rest (api/rising_branch_stop.hpp). Default car,
// 752 kg, ΔE_b = -3.4 MJ (`lap_bench --car f1-2021 --mass-kg 752 --battery-mj -3.4 --max-iter
// 250 --chain 82,84,87,89`): 91.1600 s at 82 MJ (the kink), 92.0771 s at 84 MJ with dT/dΔE_f
// 2.05 s/MJ, so 87 MJ is at least 92.08 s + 3 MJ x 0.829 s/MJ (the slope capped at 1 / P_f,max).
TEST_F(MapBuildTest, AFirstFarPointIsStoredAsItsTangentBoundUnsolved) {
  std::ofstream(dir_ / "grid.json") << R"({
      "name": "far",
      "nominal": {"fuel_mj": [82, 84, 87, 89], "battery_delta_mj": [-3.4], "mass_kg": [752]},
      "battery": {"fuel_mj": [80], "battery_delta_mj": [1], "mass_kg": [800],
                  "battery_init_mj": [3.5]}})";
  build_map_points(request("far.db"), [](const MapBuildProgress&) {});
  const auto points = stored("far.db");
  ASSERT_EQ(points.size(), 5u);
  ASSERT_EQ(points[0].status, "optimal") << points[0].reason;
  ASSERT_EQ(points[1].status, "optimal") << points[1].reason;
  EXPECT_EQ(points[2].status, kFarRisingBoundStatus) << points[2].reason;
  EXPECT_EQ(points[2].iterations, 0);
  ASSERT_TRUE(points[2].lap_time_s.has_value());
  const double fastest = std::min(*points[0].lap_time_s, *points[1].lap_time_s);
  EXPECT_GT(*points[2].lap_time_s, fastest + 3.0);
  EXPECT_GT(*points[2].lap_time_s, *points[1].lap_time_s);
  EXPECT_NE(points[2].reason.find("84.000 MJ"), std::string::npos) << points[2].reason;
  EXPECT_EQ(points[3].status, "skipped") << points[3].reason;
}

TEST(RisingBranchStop, SkipsTheLineOnlyAfterAFailurePastTheKink) {
  using engine::LapStatus;
  RisingBranchStop falling;  // failures on the falling branch or before anything converged
  falling.observe(90e6, outcome(LapStatus::kIterationLimit, 0.0));
  EXPECT_TRUE(falling.skip_reason().empty());
  falling.observe(92e6, outcome(LapStatus::kOptimal, -0.05));
  falling.observe(94e6, outcome(LapStatus::kIterationLimit, 0.0));
  EXPECT_TRUE(falling.skip_reason().empty());

  RisingBranchStop infeasible;  // an infeasible allocation says nothing about the next one
  infeasible.observe(96e6, outcome(LapStatus::kOptimal, 0.4));
  infeasible.observe(98e6, outcome(LapStatus::kInfeasible, 0.0));
  EXPECT_TRUE(infeasible.skip_reason().empty());

  RisingBranchStop clock;  // a time limit depends on the machine's load, not on the point
  clock.observe(96e6, outcome(LapStatus::kOptimal, 0.4));
  clock.observe(98e6, outcome(LapStatus::kTimeLimit, 0.0));
  EXPECT_TRUE(clock.skip_reason().empty());

  RisingBranchStop rising;
  rising.observe(94e6, outcome(LapStatus::kOptimal, -0.01));
  rising.observe(96e6, outcome(LapStatus::kOptimal, 0.45));
  EXPECT_TRUE(rising.skip_reason().empty());
  rising.observe(98e6, outcome(LapStatus::kIterationLimit, 0.0));
  const std::string why = rising.skip_reason();
  EXPECT_NE(why.find("98.000 MJ"), std::string::npos) << why;
  EXPECT_NE(why.find("+0.450 s/MJ at 96.000 MJ"), std::string::npos) << why;
  EXPECT_NE(why.find("iteration_limit"), std::string::npos) << why;
  rising.observe(100e6, outcome(LapStatus::kOptimal, 0.8));  // once stopped, the line stays so
  EXPECT_EQ(rising.skip_reason(), why);
}

// Once a line's converged lap prices fuel above 1 / P_f,max, the next point is not solved: it is
// stored with the tangent bound of that lap (slope capped at 1 / P_f,max), and the rest of the
// line is skipped. Below that price every point is solved, however slow.
TEST(RisingBranchStop, BoundsThePointAfterALapPricedAboveFullPowerTime) {
  using engine::LapStatus;
  auto lap = [](double t_s, double dt_dfuel_s_per_mj) {
    engine::LapSolution s = outcome(LapStatus::kOptimal, dt_dfuel_s_per_mj);
    s.lap_time_s = t_s;
    return s;
  };
  const double p_f_max = 1.2e6;  // 1 / P_f,max = 0.8333 s/MJ
  RisingBranchStop stop(p_f_max);
  EXPECT_FALSE(stop.far_bound_s(88e6));  // nothing solved yet
  stop.observe(90e6, lap(97.0, 0.0));
  stop.observe(94e6, lap(99.0, 0.8));
  EXPECT_FALSE(stop.far_bound_s(96e6));  // 0.8 s/MJ: solve it
  stop.observe(96e6, lap(120.0, 5.0));   // a slow minimum, priced above full-power time
  EXPECT_TRUE(stop.skip_reason().empty());
  const auto bound = stop.far_bound_s(98e6);  // 120 + 2 MJ / 1.2 MW
  ASSERT_TRUE(bound);
  EXPECT_NEAR(*bound, 120.0 + 2.0 / 1.2, 1e-9);
  const std::string why = stop.bound_reason();
  EXPECT_NE(why.find("at least 121.667 s"), std::string::npos) << why;
  EXPECT_NE(why.find("96.000 MJ"), std::string::npos) << why;
  EXPECT_FALSE(stop.skip_reason().empty());  // the rest of the line is skipped
  EXPECT_FALSE(stop.far_bound_s(100e6));     // and not bounded again

  RisingBranchStop off;  // no P_f,max: only failures stop a line
  off.observe(90e6, lap(97.0, 0.0));
  off.observe(94e6, lap(99.0, 5.0));
  EXPECT_FALSE(off.far_bound_s(100e6));
  EXPECT_TRUE(off.skip_reason().empty());
}

TEST(MapGrid, BadAxesAreNamedWithTheirLimits) {
  try {
    grid_from_json(nlohmann::json::parse(R"({"name": "x", "nominal": {"fuel_mj": [-1],
        "battery_delta_mj": [{"from": 1, "to": 0, "count": 3}], "mass_kg": [800], "extra": 1}})"),
                   "g.json");
    FAIL() << "accepted a bad grid";
  } catch (const engine::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("g.json: nominal/fuel_mj/0"), std::string::npos) << what;
    EXPECT_NE(what.find("nominal/battery_delta_mj/0/to"), std::string::npos) << what;
    EXPECT_NE(what.find("nominal/extra"), std::string::npos) << what;
  }
}

TEST(MapGrid, AxisValuesHaveTheLapInputsLimits) {
  // 500 MJ is the lap's fuel limit (engine/lap/lap_limits.hpp): a grid point beyond it could
  // not be solved, so the grid refuses it, with the lap's limit in the grid's unit.
  const auto grid_with_fuel = [](double fuel_mj) {
    return nlohmann::json{
        {"name", "x"},
        {"nominal", {{"fuel_mj", {fuel_mj}}, {"battery_delta_mj", {0}}, {"mass_kg", {800}}}},
        {"battery",
         {{"fuel_mj", {80}},
          {"battery_delta_mj", {0}},
          {"mass_kg", {800}},
          {"battery_init_mj", {2}}}}};
  };
  EXPECT_NO_THROW(grid_from_json(grid_with_fuel(500.0), "g.json"));
  try {
    grid_from_json(grid_with_fuel(500.5), "g.json");
    FAIL() << "accepted a grid point the lap refuses";
  } catch (const engine::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("g.json: nominal/fuel_mj/0"), std::string::npos) << what;
    EXPECT_NE(what.find("0 < fuel_mj <= 500"), std::string::npos) << what;
  }
}

TEST(MapGrid, PaperGridHasThePapersSizeAndStableChains) {
  const auto grid = resolve_grid("paper", "grid");
  EXPECT_EQ(grid.points.size(), 17880u);
  // Chains are lines: along Delta E_f for the nominal set, along E_b,init for the battery-limit
  // set (api/map_grid.cpp), every point in exactly one.
  std::size_t in_chains = 0, battery_lines = 0;
  std::vector<int> seen(grid.points.size(), 0);
  for (const auto& c : grid.chains) {
    in_chains += c.points.size();
    ASSERT_FALSE(c.points.empty());
    const bool battery = grid.points[c.points.front()].battery_bounds;
    battery_lines += battery ? 1 : 0;
    EXPECT_EQ(c.points.size(), 40u) << "chain " << c.index;  // 40 fuel or 40 E_b,init values
    for (const auto i : c.points) ++seen[i];
    for (std::size_t i = 1; i < c.points.size(); ++i) {
      const auto& a = grid.points[c.points[i - 1]];
      const auto& b = grid.points[c.points[i]];
      EXPECT_EQ(a.battery_bounds, b.battery_bounds);
      EXPECT_EQ(a.mass_kg, b.mass_kg);
      EXPECT_EQ(a.battery_delta_j, b.battery_delta_j);
      if (battery) {
        EXPECT_EQ(a.fuel_j, b.fuel_j);
        EXPECT_LT(a.battery_init_j, b.battery_init_j);
      } else {
        EXPECT_EQ(a.battery_init_j, b.battery_init_j);
        EXPECT_LT(a.fuel_j, b.fuel_j);
      }
    }
  }
  EXPECT_EQ(in_chains, grid.points.size());
  EXPECT_EQ(battery_lines, 5u * 3u * 13u);
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(seen.size()));
  for (std::size_t i = 0; i < grid.points.size(); ++i) {
    EXPECT_EQ(grid.points[i].index, static_cast<std::int64_t>(i));
  }
}

}  // namespace
}  // namespace pitwall::api
