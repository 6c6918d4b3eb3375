// The worker count honours the container's CPU limit: cgroup v2's cpu.max and v1's CFS quota,
// along the process's cgroup path, against the affinity count; read from fake cgroup trees.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "api/cpu_budget.hpp"

namespace pitwall::api {
namespace {

namespace fs = std::filesystem;

class CpuBudgetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("pitwall-cpu-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "root");
    files_.root = dir_ / "root";
    files_.self_cgroup = dir_ / "self-cgroup";
    self("0::/\n");
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const fs::path& relative, const std::string& text) {
    const auto path = files_.root / relative;
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
  }
  void self(const std::string& text) { std::ofstream(files_.self_cgroup) << text; }

  fs::path dir_;
  CgroupFiles files_;
};

TEST_F(CpuBudgetTest, NoCgroupFilesLeaveTheAffinity) {
  EXPECT_FALSE(cgroup_cpu_quota(files_).has_value());
  EXPECT_EQ(available_cpus(files_, 8), 8u);
  EXPECT_EQ(available_cpus(files_, 0), 1u);  // never no worker
}

TEST_F(CpuBudgetTest, V2QuotaRoundsUpAndNeverExceedsTheAffinity) {
  write("cpu.max", "200000 100000\n");
  EXPECT_DOUBLE_EQ(*cgroup_cpu_quota(files_), 2.0);
  EXPECT_EQ(available_cpus(files_, 64), 2u);
  write("cpu.max", "150000 100000\n");
  EXPECT_EQ(available_cpus(files_, 64), 2u);
  write("cpu.max", "50000 100000\n");  // half a CPU still gets one worker
  EXPECT_EQ(available_cpus(files_, 64), 1u);
  write("cpu.max", "800000 100000\n");  // a quota above the CPUs it may run on
  EXPECT_EQ(available_cpus(files_, 4), 4u);
}

TEST_F(CpuBudgetTest, V2WithoutQuotaOrUnreadableIsNoLimit) {
  write("cpu.max", "max 100000\n");
  EXPECT_FALSE(cgroup_cpu_quota(files_).has_value());
  EXPECT_EQ(available_cpus(files_, 6), 6u);
  for (const auto* text : {"", "abc 100000", "200000", "200000 0", "-5 100000", "1 2 3"}) {
    write("cpu.max", text);
    EXPECT_FALSE(cgroup_cpu_quota(files_).has_value()) << text;
  }
}

// A process in a nested cgroup: its own cpu.max and every parent's count, the smallest wins.
TEST_F(CpuBudgetTest, V2TakesTheSmallestQuotaOnThePath) {
  self("0::/kubepods/pod1/c1\n");
  write("cpu.max", "max 100000");
  write("kubepods/pod1/c1/cpu.max", "300000 100000");
  EXPECT_EQ(available_cpus(files_, 16), 3u);
  write("kubepods/pod1/cpu.max", "100000 100000");
  EXPECT_EQ(available_cpus(files_, 16), 1u);
}

// A container that sees only its own cgroup at the mount: the path it is told is not there, so
// the mount's own cpu.max is the container's.
TEST_F(CpuBudgetTest, V2PathOutsideTheMountReadsTheMount) {
  self("0::/system.slice/docker-abc.scope\n");
  write("cpu.max", "250000 100000");
  EXPECT_EQ(available_cpus(files_, 16), 3u);
}

TEST_F(CpuBudgetTest, V1CfsQuotaOfTheCpuController) {
  self("12:memory:/x\n4:cpu,cpuacct:/kubepods/pod2\n1:name=systemd:/\n");
  write("cpu,cpuacct/cpu.cfs_quota_us", "-1\n");
  write("cpu,cpuacct/cpu.cfs_period_us", "100000\n");
  EXPECT_FALSE(cgroup_cpu_quota(files_).has_value());
  write("cpu,cpuacct/kubepods/pod2/cpu.cfs_quota_us", "250000\n");
  write("cpu,cpuacct/kubepods/pod2/cpu.cfs_period_us", "100000\n");
  EXPECT_DOUBLE_EQ(*cgroup_cpu_quota(files_), 2.5);
  EXPECT_EQ(available_cpus(files_, 16), 3u);
  EXPECT_EQ(available_cpus(files_, 2), 2u);
}

TEST_F(CpuBudgetTest, V1CpuMountedAlone) {
  self("3:cpu:/\n");
  write("cpu/cpu.cfs_quota_us", "100000");
  write("cpu/cpu.cfs_period_us", "50000");
  EXPECT_EQ(available_cpus(files_, 16), 2u);
}

// This process: at least one CPU, and no more than it may run on.
TEST(CpuBudget, ThisProcess) {
  const auto n = available_cpus();
  EXPECT_GE(n, 1u);
  EXPECT_LE(n, affinity_cpus());
}

}  // namespace
}  // namespace pitwall::api
