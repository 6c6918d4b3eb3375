// The pitwall binary end to end: exit codes, --help, the three output formats, and bad input
// named with its limit. Runs the real binary (PITWALL_CLI_PATH) through a shell.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "api/version.hpp"
#include "tests/support/run_cli.hpp"

namespace {

using pitwall::testing::pitwall;

TEST(Cli, HelpListsCommandsAndExitsZero) {
  const auto r = pitwall("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* c : {"track import", "track show", "track derive", "lap", "map build"}) {
    EXPECT_NE(r.out.find(c), std::string::npos) << c;
  }
}

TEST(Cli, VersionIsTheProjectVersion) {
  const auto r = pitwall("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out, "pitwall " + std::string(pitwall::api::kVersion) + "\n");
  // A release version: MAJOR.MINOR.PATCH, as CMake's project(VERSION) gives it.
  EXPECT_TRUE(std::regex_match(std::string(pitwall::api::kVersion), std::regex(R"(\d+\.\d+\.\d+)")))
      << pitwall::api::kVersion;
}

TEST(Cli, NoCommandOrUnknownCommandIsAnError) {
  EXPECT_EQ(pitwall("").code, 2);
  const auto r = pitwall("fly");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("unknown command 'fly'"), std::string::npos) << r.out;
}

TEST(Cli, EveryCommandHasHelp) {
  for (const char* c : {"track import", "track show", "track derive", "lap", "map build"}) {
    const auto r = pitwall(std::string(c) + " --help");
    EXPECT_EQ(r.code, 0) << c;
    EXPECT_NE(r.out.find("--format"), std::string::npos) << c;
  }
}

TEST(Cli, UnknownFlagAndBadValuesNameTheFlagAndLimit) {
  auto r = pitwall("lap --track bahrain --speed 3");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--speed"), std::string::npos) << r.out;
  r = pitwall("lap --track bahrain --method qss --step-m -1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--step-m"), std::string::npos) << r.out;
  r = pitwall("lap --track bahrain --method qss --mass-kg abc");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--mass-kg"), std::string::npos) << r.out;
  r = pitwall("lap --track nowhere --method qss");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("bahrain"), std::string::npos) << "should list the built-ins: " << r.out;
  r = pitwall("lap --track bahrain --method qss --format xml");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--format"), std::string::npos) << r.out;
}

TEST(Cli, QssLapInAllThreeFormats) {
  const auto table = pitwall("lap --method qss --track bahrain");
  ASSERT_EQ(table.code, 0) << table.out;
  EXPECT_NE(table.out.find("lap_time_s"), std::string::npos);

  const auto json = pitwall("lap --method qss --track bahrain --format json");
  ASSERT_EQ(json.code, 0) << json.out;
  const auto doc = nlohmann::json::parse(json.out);
  const double lap = doc.at("lap_time_s").get<double>();
  EXPECT_GT(lap, 80.0);
  EXPECT_LT(lap, 120.0);
  EXPECT_GT(doc.at("top_speed_kph").get<double>(), 280.0);

  const auto csv = pitwall("lap --method qss --track bahrain --format csv");
  ASSERT_EQ(csv.code, 0) << csv.out;
  EXPECT_NE(csv.out.find(","), std::string::npos);
  EXPECT_NE(csv.out.find("lap_time_s"), std::string::npos);
}

}  // namespace
