// The adaptive map build as the server runs it (server/job_runner.cpp): the worker task
// `map_build_adaptive` with a map request's body, given to `pitwall worker` through the same
// worker pool, streams progress lines and ends with the use case's report, the map written.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/map_adaptive_build.hpp"
#include "api/service_requests.hpp"
#include "api/worker_pool.hpp"
#include "tests/api/adaptive_test_box.hpp"

namespace pitwall::api {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class AdaptiveWorkerTaskTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pitwall-adaptive-task-" + std::to_string(::getpid()));
    test::make_adaptive_test_box(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs one task in a `pitwall worker` (as the server's jobs do); its lines in order.
  std::vector<json> run_task(const json& task) const {
    WorkerPoolOptions options;
    options.argv = {PITWALL_CLI_PATH, "worker"};
    options.task_timeout = std::chrono::minutes(5);
    options.own_process_group = true;
    WorkerPool pool(options);
    std::vector<json> lines;
    pool.run(
        {task.dump()}, [&](const WorkerLine& l) { lines.push_back(json::parse(l.json)); },
        [&](const WorkerFailure& f) { ADD_FAILURE() << f.reason; });
    return lines;
  }
  fs::path dir_;
};

TEST_F(AdaptiveWorkerTaskTest, TheServersTaskRunsTheAdaptiveBuildAndReportsProgress) {
  // The budget cuts the initial design to its first points: one committee fit, then the map.
  const json body = {{"grid", (dir_ / "grid.json").string()},
                     {"step_m", 50},
                     {"adaptive", {{"max_solves", 24}, {"validation_grid", nullptr}}}};
  const auto db = (dir_ / "build.db").string();
  const auto lines = run_task({{"kind", "use_case"},
                               {"use_case", "map_build_adaptive"},
                               {"body", body},
                               {"db_path", db},
                               {"workers", 2}});
  ASSERT_FALSE(lines.empty());
  const json& last = lines.back();
  ASSERT_EQ(last.value("type", ""), "result") << last.dump();
  const json& doc = last.at("document");
  EXPECT_EQ(doc.at("stop"), "budget_spent");
  EXPECT_EQ(doc.at("solves_used").get<int>(), 24);
  EXPECT_EQ(doc.at("database"), db);
  EXPECT_EQ(doc.at("rounds").get<int>(), 1);
  EXPECT_EQ(doc.at("per_round").size(), 1u);
  EXPECT_FALSE(doc.contains("validation"));
  // The id the server's POST /v1/maps gives the object is the map's.
  const auto request = map_request_from_json(body, "request body");
  ASSERT_TRUE(request.adaptive);
  EXPECT_EQ(doc.at("map_id"), resolve_adaptive_inputs(request.inputs, request.adaptive->design).id);
  EXPECT_TRUE(fs::exists(doc.at("map").at("file").get<std::string>()));
  EXPECT_TRUE(find_map(doc.at("map_id").get<std::string>()));
  // Progress: the sampling phase against the budget, the round's end a line of its own.
  bool round_done = false;
  for (std::size_t i = 0; i + 1 < lines.size(); ++i) {
    ASSERT_EQ(lines[i].value("type", ""), "progress") << lines[i].dump();
    EXPECT_EQ(lines[i].value("phase", ""), "sampling");
    EXPECT_EQ(lines[i].value("max_solves", 0), 24);
    round_done = round_done || lines[i].value("round_done", false);
  }
  EXPECT_TRUE(round_done);
}

TEST_F(AdaptiveWorkerTaskTest, ABadAdaptiveMemberIsTheTasksErrorNamingIt) {
  const auto lines = run_task({{"kind", "use_case"},
                               {"use_case", "map_build_adaptive"},
                               {"body", {{"adaptive", {{"max_solves", 0}}}}}});
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].value("type", ""), "error");
  EXPECT_EQ(lines[0].value("class", ""), "invalid");
  EXPECT_EQ(lines[0].at("problems").at(0).at("field"), "request body: adaptive/max_solves");
}

}  // namespace
}  // namespace pitwall::api
