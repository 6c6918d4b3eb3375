// Shards of one build merge into the map a single-process build fits, their inputs recovered
// from the shard databases' records (no input flag, no input file read again); shards of
// different builds, incomplete merges, records without a request and damaged records are
// refused naming what is wrong; an Indexed Job's JOB_COMPLETION_INDEX picks the shard.
// Lap times are the synthetic surface's (synthetic_build.hpp), so no solve runs.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>

#include "api/map_build.hpp"
#include "api/map_use_cases.hpp"
#include "storage/map_build_store.hpp"
#include "tests/engine/map/scratch_dir.hpp"
#include "tests/engine/map/synthetic_build.hpp"
#include "tests/support/input_error.hpp"
#include "tests/support/run_cli.hpp"

namespace pitwall {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class MapMergeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        map_test::scratch_dir() / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "shards");
    grid_ = dir_ / "grid.json";
    write_grid(grid_, "merge");
    inputs_.grid = grid_.string();
    in_ = api::resolve_map_inputs(inputs_);
  }
  static void write_grid(const fs::path& path, const std::string& name) {
    std::ofstream(path) << R"({"name": ")" << name << R"(",
      "nominal": {"fuel_mj": [60, 66, 72, 76, 80, 82, 84, 86, 88, 90, 92, 94, 97, 100],
                  "battery_delta_mj": [-2, 0, 2], "mass_kg": [752, 807, 862]},
      "battery": {"fuel_mj": [83.83], "battery_delta_mj": [-2, 0, 2], "mass_kg": [807],
                  "battery_init_mj": [0, 1, 2, 3, 4]}})";
  }
  // Shard k of n of `in`, as `map build --shard k/n` names and records it.
  static fs::path store_shard(const api::ResolvedMapInputs& in, const fs::path& folder,
                              std::size_t k, std::size_t n, const std::string& record) {
    auto part = in;
    part.grid.points.clear();
    for (const auto& chain : in.grid.chains) {
      if (chain.index % n != k - 1) continue;
      for (const auto i : chain.points) part.grid.points.push_back(in.grid.points[i]);
    }
    const auto path = folder / (in.id.substr(0, 16) + ".shard-" + std::to_string(k) + "-of-" +
                                std::to_string(n) + ".db");
    map_test::store_synthetic_points(part, path.string(), record);
    return path;
  }
  void store_shards(std::size_t n) {
    for (std::size_t k = 1; k <= n; ++k)
      store_shard(in_, dir_ / "shards", k, n, api::build_record(in_).dump());
  }
  api::MapMerge merge(bool require_complete) {
    api::MapMergeRequest r;
    r.shards = {(dir_ / "shards").string()};
    r.db_path = (dir_ / "merged.db").string();
    r.require_complete = require_complete;
    return api::merge_map_shards(r);
  }

  fs::path dir_, grid_;
  api::MapInputs inputs_;
  api::ResolvedMapInputs in_;
};

// The map fitted from the merged shards is the map of the whole build, file for file, with the
// grid file gone: the inputs come from the shards' records.
TEST_F(MapMergeTest, ShardsMergeAndFitIntoTheWholeBuildsMap) {
  map_test::store_synthetic_points(in_, (dir_ / "whole.db").string(),
                                   api::build_record(in_).dump());
  api::MapFitRequest fit;
  fit.inputs = inputs_;
  fit.db_path = (dir_ / "whole.db").string();
  fit.out_dir = (dir_ / "whole").string();
  fit.name = "m";
  api::fit_map(fit);

  store_shards(3);
  fs::remove(grid_);
  const auto run = testing::pitwall("map merge " + (dir_ / "shards").string() + " --db " +
                                    (dir_ / "merged.db").string() + " --out-dir " +
                                    (dir_ / "merged").string() + " --name m --format json");
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_NE(run.out.find("\"complete\": true"), std::string::npos) << run.out;
  for (const auto* file : {"m.json", "m.points.csv"}) {
    const auto whole = slurp(dir_ / "whole" / file);
    ASSERT_FALSE(whole.empty()) << file;
    EXPECT_EQ(slurp(dir_ / "merged" / file), whole) << file;
  }
  const auto m = api::resolve_map((dir_ / "merged" / "m.json").string(), "map");
  EXPECT_EQ(m.id, in_.id);
  EXPECT_EQ(m.document.provenance.at("track").at("name"), "bahrain");
  EXPECT_EQ(m.document.provenance.at("grid").at("name"), "merge");
  // The points file keeps each solved lap's sensitivities exactly as the build stored them.
  storage::MapBuildStore merged((dir_ / "merged.db").string(), in_.id,
                                api::build_record(in_).dump());
  std::map<std::tuple<double, double, double, double>, storage::MapPointRecord> stored;
  for (const auto& r : merged.points())
    stored[{r.fuel_j, r.battery_delta_j, r.mass_kg, r.battery_init_j}] = r;
  const auto points = api::read_map_points(m);
  ASSERT_FALSE(points.empty());
  for (const auto& p : points) {
    ASSERT_EQ(p.has_gradient, p.is_lap());
    if (!p.has_gradient) continue;
    const auto& r = stored.at({p.fuel_j, p.battery_delta_j, p.mass_kg, p.battery_init_j});
    EXPECT_EQ(p.gradient(0), *r.dt_dfuel_s_per_j);
    EXPECT_EQ(p.gradient(1), *r.dt_dbattery_s_per_j);
    EXPECT_EQ(p.gradient(2), *r.dt_dmass_s_per_kg);
  }
}

TEST_F(MapMergeTest, TheRecordHoldsTheRequestBesideTheHashedInputs) {
  const auto record = api::build_record(in_);
  EXPECT_EQ(record.at("request").at("track"), "bahrain");
  EXPECT_EQ(record.at("request").at("grid"), grid_.string());
  store_shards(1);
  const auto back = api::recorded_map_inputs(
      (dir_ / "shards" / (in_.id.substr(0, 16) + ".shard-1-of-1.db")).string(), "shards");
  EXPECT_EQ(back.id, in_.id);
  EXPECT_EQ(back.inputs, in_.inputs);
  EXPECT_EQ(back.grid.points.size(), in_.grid.points.size());
  EXPECT_EQ(back.request.regulations, "f1-2014-2021");
  EXPECT_EQ(back.solver_revision, in_.solver_revision);
}

TEST_F(MapMergeTest, ShardsOfAnotherBuildAreRefusedBeforeAnythingIsWritten) {
  store_shards(2);
  write_grid(dir_ / "other.json", "other");
  auto other_inputs = inputs_;
  other_inputs.grid = (dir_ / "other.json").string();
  const auto other = api::resolve_map_inputs(other_inputs);
  ASSERT_NE(other.id, in_.id);
  store_shard(other, dir_ / "shards", 1, 2, api::build_record(other).dump());
  std::string message;
  EXPECT_EQ(testing::field_of([&] { merge(false); }, nullptr, &message), "shards");
  EXPECT_NE(message.find(other.id.substr(0, 16)), std::string::npos) << message;
  EXPECT_NE(message.find(in_.id.substr(0, 16)), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(dir_ / "merged.db"));
  const auto run = testing::pitwall("map merge " + (dir_ / "shards").string() + " --db " +
                                    (dir_ / "merged.db").string());
  EXPECT_EQ(run.code, 2) << run.out;
  EXPECT_NE(run.out.find("one build at a time"), std::string::npos) << run.out;
}

TEST_F(MapMergeTest, AnIncompleteMergeNamesTheShardsThatLackPoints) {
  store_shards(3);
  fs::remove(dir_ / "shards" / (in_.id.substr(0, 16) + ".shard-2-of-3.db"));
  std::string message;
  EXPECT_EQ(testing::field_of([&] { merge(true); }, nullptr, &message), "shards");
  EXPECT_NE(message.find("shards 2/3 are missing"), std::string::npos) << message;
  const auto partial = merge(false);
  EXPECT_FALSE(partial.complete);
  EXPECT_EQ(partial.report.document.at("shards_lacking_points"), nlohmann::json({"2/3"}));
  EXPECT_LT(partial.report.document.at("points_stored").get<std::size_t>(), in_.grid.points.size());
}

// A shard written before build databases recorded their request merges when its build is named
// by the input flags, and says so when it is not; a record that does not hash to its id is
// damaged.
TEST_F(MapMergeTest, ShardsWithoutARecordedRequestNeedTheInputFlags) {
  const auto shard = store_shard(in_, dir_ / "shards", 1, 1, in_.inputs.dump());
  std::string message;
  EXPECT_EQ(testing::field_of([&] { merge(false); }, nullptr, &message), "shards");
  EXPECT_NE(message.find("--track"), std::string::npos) << message;
  api::MapMergeRequest r;
  r.shards = {shard.string()};
  r.inputs = inputs_;
  r.db_path = (dir_ / "named.db").string();
  EXPECT_TRUE(api::merge_map_shards(r).complete);

  auto record = api::build_record(in_);
  record["step_m"] = 7.5;
  fs::create_directories(dir_ / "damaged");
  const auto damaged = store_shard(in_, dir_ / "damaged", 1, 1, record.dump());
  EXPECT_EQ(testing::field_of([&] { api::recorded_map_inputs(damaged.string(), "shards"); },
                              nullptr, &message),
            "shards");
  EXPECT_NE(message.find("damaged"), std::string::npos) << message;
  EXPECT_EQ(testing::field_of([&] { api::recorded_map_inputs(grid_.string(), "shards"); }),
            "shards");
}

TEST(ShardOfJobIndex, CountsFromZeroToTheShardsFromOne) {
  EXPECT_EQ(api::shard_of_job_index(3, "0").k, 1u);
  EXPECT_EQ(api::shard_of_job_index(3, "2").k, 3u);
  EXPECT_EQ(api::shard_of_job_index(3, "2").n, 3u);
  for (const char* bad : {static_cast<const char*>(nullptr), "", "3", "-1", "1.0", " 1", "x",
                          "99999999999999999999999"}) {
    std::string limit;
    EXPECT_EQ(testing::field_of([&] { api::shard_of_job_index(3, bad); }, &limit),
              "JOB_COMPLETION_INDEX")
        << (bad ? bad : "unset");
    EXPECT_NE(limit.find("< 3"), std::string::npos) << limit;
  }
}

// The flags of `map build` in an Indexed Job: --shard-count with the Job's index; with --shard
// it is ambiguous, without the index it cannot know its shard. All refused before a solve, and
// also when the map exists (the shipped default map's inputs: no --grid).
TEST(ShardOfJobIndex, MapBuildRefusesAmbiguousOrMissingShards) {
  map_test::scratch_dir();
  ::unsetenv("JOB_COMPLETION_INDEX");
  auto run = testing::pitwall("map build --shard 1/2 --shard-count 2");
  EXPECT_EQ(run.code, 2) << run.out;
  EXPECT_NE(run.out.find("--shard-count"), std::string::npos) << run.out;
  run = testing::pitwall("map build --grid pit --shard 1/2 --shard-count 2");
  EXPECT_EQ(run.code, 2) << run.out;
  run = testing::pitwall("map build --grid pit --shard-count 2");
  EXPECT_EQ(run.code, 2) << run.out;
  EXPECT_NE(run.out.find("JOB_COMPLETION_INDEX: is not set"), std::string::npos) << run.out;
  run = testing::pitwall("map build --grid pit --shard-count 0");
  EXPECT_EQ(run.code, 2) << run.out;
  EXPECT_NE(run.out.find("shard-count"), std::string::npos) << run.out;
  ::setenv("JOB_COMPLETION_INDEX", "2", 1);
  run = testing::pitwall("map build --grid pit --shard-count 2");
  ::unsetenv("JOB_COMPLETION_INDEX");
  EXPECT_EQ(run.code, 2) << run.out;
  EXPECT_NE(run.out.find("JOB_COMPLETION_INDEX: is 2"), std::string::npos) << run.out;
}

}  // namespace
}  // namespace pitwall
