// The map-build database: points survive reopening and SIGKILL, a file of another build is
// refused, shards merge, and a schema newer than this build's is not misread.
#include "storage/map_build_store.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

namespace pitwall::storage {
namespace {

class MapBuildStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("pitwall-store-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

MapPointRecord point(std::int64_t i) {
  MapPointRecord p;
  p.index = i;
  p.dataset = i % 2 ? "battery" : "nominal";
  p.fuel_j = 80e6 + static_cast<double>(i);
  p.battery_delta_j = -1e6;
  p.mass_kg = 800;
  p.battery_init_j = 2e6;
  p.status = i % 5 == 4 ? "infeasible" : "optimal";
  p.reason = i % 5 == 4 ? "fuel allocation below the periodic-lap minimum" : "";
  if (p.status == "optimal") {
    p.lap_time_s = 95.0 + 0.001 * static_cast<double>(i);
    p.dt_dfuel_s_per_j = -1.2e-7 * static_cast<double>(i + 1);
    p.dt_dbattery_s_per_j = 4e-7;
    p.dt_dmass_s_per_kg = 0.03;
  }
  p.iterations = 30 + i;
  p.solve_time_s = 0.25;
  return p;
}

TEST_F(MapBuildStoreTest, PointsRoundTripAndSurviveReopening) {
  {
    MapBuildStore store(file("b.db"), "hash-a", R"({"grid":"default"})");
    for (int i = 0; i < 10; ++i) store.put(point(i));
  }
  MapBuildStore store(file("b.db"), "hash-a", R"({"grid":"default"})");
  EXPECT_EQ(store.count(), 10u);
  EXPECT_EQ(store.inputs_json(), R"({"grid":"default"})");
  const auto points = store.points();
  ASSERT_EQ(points.size(), 10u);
  for (int i = 0; i < 10; ++i) {
    const auto want = point(i);
    EXPECT_EQ(points[i].index, want.index);
    EXPECT_EQ(points[i].dataset, want.dataset);
    EXPECT_EQ(points[i].fuel_j, want.fuel_j);
    EXPECT_EQ(points[i].status, want.status);
    EXPECT_EQ(points[i].reason, want.reason);
    EXPECT_EQ(points[i].lap_time_s, want.lap_time_s);
    EXPECT_EQ(points[i].iterations, want.iterations);
    EXPECT_EQ(points[i].dt_dfuel_s_per_j, want.dt_dfuel_s_per_j);
    EXPECT_EQ(points[i].dt_dbattery_s_per_j, want.dt_dbattery_s_per_j);
    EXPECT_EQ(points[i].dt_dmass_s_per_kg, want.dt_dmass_s_per_kg);
  }
  EXPECT_EQ(store.integrity_check(), "ok");
}

TEST_F(MapBuildStoreTest, FileOfAnotherBuildIsRefused) {
  { MapBuildStore store(file("b.db"), "hash-a", "{}"); }
  try {
    MapBuildStore store(file("b.db"), "hash-b", "{}");
    FAIL() << "opened another build's file";
  } catch (const StorageError& e) {
    EXPECT_NE(std::string(e.what()).find("hash-a"), std::string::npos) << e.what();
  }
}

TEST_F(MapBuildStoreTest, ShardsMergeWithoutDuplicates) {
  MapBuildStore main(file("main.db"), "h", "{}");
  {
    MapBuildStore shard(file("s1.db"), "h", "{}");
    for (int i = 0; i < 6; ++i) shard.put(point(i));
  }
  main.put(point(0));
  EXPECT_EQ(main.merge_from(file("s1.db")), 5u);
  EXPECT_EQ(main.count(), 6u);
  EXPECT_THROW(main.merge_from(file("missing.db")), StorageError);
  { MapBuildStore other(file("other.db"), "not-h", "{}"); }
  EXPECT_THROW(main.merge_from(file("other.db")), StorageError);
}

// A build stored before points kept their sensitivities opens, keeps its points and reads them
// with none, and a point stored after has them.
TEST_F(MapBuildStoreTest, ABuildWithoutSensitivitiesMigratesAndKeepsItsPoints) {
  {
    Database db(file("old.db"), {});
    db.exec(R"sql(
CREATE TABLE build (id INTEGER PRIMARY KEY CHECK (id = 1), inputs_hash TEXT NOT NULL,
                    inputs_json TEXT NOT NULL);
CREATE TABLE points (grid_index INTEGER PRIMARY KEY, dataset TEXT NOT NULL, fuel_j REAL NOT NULL,
  battery_delta_j REAL NOT NULL, mass_kg REAL NOT NULL, battery_init_j REAL NOT NULL,
  status TEXT NOT NULL, reason TEXT NOT NULL, lap_time_s REAL, iterations INTEGER NOT NULL,
  solve_time_s REAL NOT NULL, stored_at TEXT NOT NULL DEFAULT 'then');
INSERT INTO build VALUES (1, 'h', '{}');
INSERT INTO points (grid_index, dataset, fuel_j, battery_delta_j, mass_kg, battery_init_j, status,
  reason, lap_time_s, iterations, solve_time_s) VALUES (0, 'nominal', 8e7, 0, 800, 2e6, 'optimal',
  '', 95.5, 31, 0.2);
PRAGMA user_version=1;)sql");
  }
  MapBuildStore store(file("old.db"), "h", "{}");
  store.put(point(1));
  const auto points = store.points();
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].lap_time_s, 95.5);
  EXPECT_FALSE(points[0].dt_dfuel_s_per_j.has_value());
  EXPECT_FALSE(points[0].dt_dmass_s_per_kg.has_value());
  EXPECT_EQ(points[1].dt_dfuel_s_per_j, point(1).dt_dfuel_s_per_j);
  EXPECT_EQ(store.integrity_check(), "ok");
}

TEST_F(MapBuildStoreTest, NewerSchemaIsRefused) {
  {
    Database db(file("new.db"), {});
    db.exec("PRAGMA user_version=99");
  }
  EXPECT_THROW(MapBuildStore(file("new.db"), "h", "{}"), StorageError);
}

// A writer killed with SIGKILL in the middle of writing loses no point it had acknowledged,
// and the file stays sound.
TEST_F(MapBuildStoreTest, AcknowledgedPointsSurviveSigkill) {
  int ack[2];
  ASSERT_EQ(::pipe(ack), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(ack[0]);
    MapBuildStore store(file("k.db"), "h", "{}");
    for (std::int64_t i = 0;; ++i) {
      store.put(point(i));
      const auto n = static_cast<std::uint32_t>(i + 1);
      if (::write(ack[1], &n, sizeof n) != sizeof n) _exit(1);
    }
  }
  ::close(ack[1]);
  std::uint32_t acknowledged = 0, n = 0;
  while (acknowledged < 200 && ::read(ack[0], &n, sizeof n) == sizeof n) acknowledged = n;
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  while (::read(ack[0], &n, sizeof n) == sizeof n) acknowledged = n;
  ::close(ack[0]);
  ASSERT_TRUE(WIFSIGNALED(status));
  MapBuildStore store(file("k.db"), "h", "{}");
  EXPECT_EQ(store.integrity_check(), "ok");
  EXPECT_GE(store.count(), acknowledged);
  EXPECT_GE(acknowledged, 200u);
}

}  // namespace
}  // namespace pitwall::storage
