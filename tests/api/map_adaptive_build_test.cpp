// The adaptive map build end to end with real worker processes and lap solves (Bahrain at a
// coarse step, a tiny budget): killed with SIGKILL mid-way, it resumes without losing or
// solving again a stored point and ends with the points of an uninterrupted build.
#include "api/map_adaptive_build.hpp"

#include <gtest/gtest.h>

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include "storage/map_build_store.hpp"
#include "tests/api/adaptive_test_box.hpp"

namespace pitwall::api {
namespace {

namespace fs = std::filesystem;

class AdaptiveBuildTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("pitwall-adaptive-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    test::make_adaptive_test_box(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  AdaptiveBuildRequest request(const std::string& db) const {
    AdaptiveBuildRequest r;
    r.inputs.grid = (dir_ / "grid.json").string();
    r.inputs.step_m = 50.0;  // a coarse lap: solves of a few tenths of a second
    r.design.line_points = 4;
    r.design.initial_nominal = 20;  // 5 lines of 4
    r.design.initial_battery = 4;
    r.design.batch_nominal = 4;  // a line a round
    r.design.batch_battery = 1;
    r.design.committee = 2;
    r.design.candidates = 200;
    r.target_rmse_s = 1e-6;  // the budget stops it: a round or two after the initial design
    r.max_solves = 28;
    r.jobs = 2;
    r.db_path = (dir_ / db).string();
    r.out_dir = (dir_ / ("maps-" + db)).string();
    r.validation_grid = "";
    r.worker_command = {PITWALL_CLI_PATH, "worker"};
    return r;
  }
  std::map<std::int64_t, storage::MapPointRecord> stored(const std::string& db) const {
    const auto r = request(db);
    const auto in = resolve_adaptive_inputs(r.inputs, r.design);
    storage::MapBuildStore store((dir_ / db).string(), in.id, build_record(in).dump());
    EXPECT_EQ(store.integrity_check(), "ok");
    std::map<std::int64_t, storage::MapPointRecord> out;
    for (auto& p : store.points()) out.emplace(p.index, std::move(p));
    return out;
  }
  fs::path dir_;
};

TEST_F(AdaptiveBuildTest, SigkilledBuildResumesWithNoLostPointAndTheSamePoints) {
  const auto whole_report = build_adaptive_map(request("whole.db"), {});
  EXPECT_EQ(whole_report.document["stop"], "budget_spent");
  EXPECT_EQ(whole_report.document["solves_used"].get<std::size_t>(), 28u);
  // A round's line keeps only its points inside the box, so how many rounds the budget allows
  // depends on where the committee puts them; every round is reported, the last at the budget.
  const auto& per_round = whole_report.document["per_round"];
  EXPECT_GE(per_round.size(), 2u);
  EXPECT_EQ(per_round.size(), whole_report.document["rounds"].get<std::size_t>());
  EXPECT_EQ(per_round.back()["solves"].get<int>(), 28);
  EXPECT_TRUE(fs::exists(whole_report.document["map"]["file"].get<std::string>()));
  const auto whole = stored("whole.db");
  ASSERT_EQ(whole.size(), 28u);

  // Killed once three points of the initial design are stored (the child blocks in its
  // progress callback, so nothing more is stored), as the grid build's test does.
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::setpgid(0, 0);
    ::close(ready[0]);
    try {
      build_adaptive_map(request("k.db"), [&](const AdaptiveBuildProgress& p) {
        if (p.solved < 3) return;
        const char stored_some = 1;
        if (::write(ready[1], &stored_some, 1) != 1) _exit(126);
        for (;;) ::pause();
      });
    } catch (...) {
    }
    _exit(127);
  }
  ::setpgid(child, child);
  ::close(ready[1]);
  pollfd p{ready[0], POLLIN, 0};
  char byte = 0;
  const bool stored_some = ::poll(&p, 1, 300'000) == 1 && ::read(ready[0], &byte, 1) == 1;
  ::close(ready[0]);
  ::kill(-child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(stored_some) << "the build stored no point (exit status " << status << ")";
  const auto before = stored("k.db");
  ASSERT_GE(before.size(), 3u);
  ASSERT_LT(before.size(), 28u);

  const auto report = build_adaptive_map(request("k.db"), {});
  EXPECT_EQ(report.document["solves_resumed"].get<std::size_t>(), before.size());
  EXPECT_EQ(report.document["solves_this_run"].get<std::size_t>(), 28u - before.size());
  const auto after = stored("k.db");
  ASSERT_EQ(after.size(), 28u);
  for (const auto& [index, r] : before) {
    EXPECT_EQ(after.at(index).lap_time_s, r.lap_time_s) << "point " << index << " solved again";
    EXPECT_EQ(after.at(index).solve_time_s, r.solve_time_s) << "point " << index;
  }
  // The same points as the uninterrupted build, in the same order. A point solved after the
  // resume starts its chain without its predecessor's warm start: its lap time may move by
  // ~1e-10 s, far below what would change the loop's choices.
  for (const auto& [index, w] : whole) {
    const auto& a = after.at(index);
    EXPECT_EQ(a.dataset, w.dataset) << "point " << index;
    EXPECT_DOUBLE_EQ(a.fuel_j, w.fuel_j) << "point " << index;
    EXPECT_DOUBLE_EQ(a.battery_delta_j, w.battery_delta_j) << "point " << index;
    EXPECT_DOUBLE_EQ(a.mass_kg, w.mass_kg) << "point " << index;
    EXPECT_DOUBLE_EQ(a.battery_init_j, w.battery_init_j) << "point " << index;
    EXPECT_EQ(a.status, w.status) << "point " << index;
    if (a.lap_time_s && w.lap_time_s) {
      EXPECT_NEAR(*a.lap_time_s, *w.lap_time_s, 1e-6) << "point " << index;
    }
  }
}

// Cancelled while round 1's batch is being solved: the loop leaves without a result, and the
// report still gives round 0, which was fitted.
TEST_F(AdaptiveBuildTest, CancelledMidBatchReportsTheRoundsFitted) {
  bool fitted = false, cancel = false;
  std::size_t solved_at_fit = 0;
  const auto report = build_adaptive_map(
      request("c.db"),
      [&](const AdaptiveBuildProgress& p) {
        if (p.round_done && !fitted) {
          fitted = true;
          solved_at_fit = p.solved;
        } else if (fitted && p.solved > solved_at_fit) {
          cancel = true;
        }
      },
      {}, [&] { return cancel; });
  ASSERT_TRUE(cancel);
  EXPECT_EQ(report.document["stop"], "cancelled");
  ASSERT_EQ(report.document["per_round"].size(), 1u);
  EXPECT_EQ(report.document["per_round"][0]["round"].get<int>(), 0);
  EXPECT_EQ(report.document["per_round"][0]["solves"].get<int>(), 24);
  EXPECT_EQ(report.document["rounds"].get<std::size_t>(), 1u);
  EXPECT_GT(report.document["estimated_rmse_s"].get<double>(), 0.0);
}

}  // namespace
}  // namespace pitwall::api
