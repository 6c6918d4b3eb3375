// The service database's jobs: a job's detail (what it is doing now) is stored with its
// progress, kept when a progress update does not say, and survives reopening.
#include "storage/service_store.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

namespace pitwall::storage {
namespace {

class ServiceStoreJobsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("pitwall-service-store-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string db() const { return (dir_ / "pitwall.db").string(); }
  std::filesystem::path dir_;
};

JobRecord job(const std::string& id) {
  JobRecord j;
  j.id = id;
  j.kind = "race_direct";
  j.state = "running";
  j.object_id = "0123";
  return j;
}

TEST_F(ServiceStoreJobsTest, ANewJobHasNoDetail) {
  ServiceStore store(db());
  store.insert_job(job("a"));
  EXPECT_EQ(store.find_job("a")->detail_json, "null");
}

TEST_F(ServiceStoreJobsTest, DetailIsStoredWithProgressAndKeptWhenAnUpdateDoesNotSay) {
  const std::string detail = R"({"iteration":2,"iteration_done":false,"mu":1e-05})";
  {
    ServiceStore store(db());
    store.insert_job(job("a"));
    store.insert_job(job("b"));
    store.update_job_progress("a", 1, 8, 12.5, std::nullopt, detail);
    const auto a = store.find_job("a");
    EXPECT_EQ(a->detail_json, detail);
    EXPECT_EQ(a->done, 1);
    // Progress without a detail keeps the last one; other jobs are untouched.
    store.update_job_progress("a", 2, 8, 25.0, std::nullopt);
    EXPECT_EQ(store.find_job("a")->detail_json, detail);
    EXPECT_EQ(store.find_job("a")->done, 2);
    EXPECT_EQ(store.find_job("b")->detail_json, "null");
  }
  ServiceStore reopened(db());
  EXPECT_EQ(reopened.find_job("a")->detail_json, detail);
  EXPECT_EQ(reopened.list_jobs({}).size(), 2u);
}

// Idempotency keys: claimed once, replayed after completion, another body told apart, freed by a
// release, by their expiry and (an unanswered claim) by a restart.
TEST_F(ServiceStoreJobsTest, AnIdempotencyKeyIsClaimedOnceAndReplayed) {
  {
    ServiceStore store(db());
    EXPECT_EQ(store.claim_idempotency_key("/v1/plans", "k", "h1", 3600).outcome,
              IdempotencyClaim::kClaimed);
    EXPECT_EQ(store.claim_idempotency_key("/v1/plans", "k", "h1", 3600).outcome,
              IdempotencyClaim::kInProgress);
    EXPECT_EQ(store.claim_idempotency_key("/v1/sweeps", "k", "h1", 3600).outcome,
              IdempotencyClaim::kClaimed);  // keys are per route
    store.complete_idempotency_key("/v1/plans", "k", 201, "/v1/plans/ab", "{\"id\":\"ab\"}");
    const auto replay = store.claim_idempotency_key("/v1/plans", "k", "h1", 3600);
    EXPECT_EQ(replay.outcome, IdempotencyClaim::kReplay);
    EXPECT_EQ(replay.status, 201);
    EXPECT_EQ(replay.location, "/v1/plans/ab");
    EXPECT_EQ(replay.response, "{\"id\":\"ab\"}");
    EXPECT_EQ(store.claim_idempotency_key("/v1/plans", "k", "h2", 3600).outcome,
              IdempotencyClaim::kOtherBody);
    store.release_idempotency_key("/v1/plans", "k");  // a completed key is not released
    EXPECT_EQ(store.claim_idempotency_key("/v1/plans", "k", "h1", 3600).outcome,
              IdempotencyClaim::kReplay);
    EXPECT_EQ(store.claim_idempotency_key("/v1/plans", "r", "h1", 3600).outcome,
              IdempotencyClaim::kClaimed);
    store.release_idempotency_key("/v1/plans", "r");
    EXPECT_EQ(store.claim_idempotency_key("/v1/plans", "r", "h1", 3600).outcome,
              IdempotencyClaim::kClaimed);
  }
  ServiceStore reopened(db());  // the answered key survives, the unanswered claim is freed
  EXPECT_EQ(reopened.claim_idempotency_key("/v1/plans", "k", "h1", 3600).outcome,
            IdempotencyClaim::kReplay);
  EXPECT_EQ(reopened.claim_idempotency_key("/v1/plans", "r", "h2", 3600).outcome,
            IdempotencyClaim::kClaimed);
  usleep(5000);  // older than an expiry of 0 s: dropped
  EXPECT_EQ(reopened.claim_idempotency_key("/v1/plans", "k", "h2", 0).outcome,
            IdempotencyClaim::kClaimed);
  EXPECT_EQ(reopened.integrity_check(), "ok");
}

}  // namespace
}  // namespace pitwall::storage
