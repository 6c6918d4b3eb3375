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

TEST(Cli, AGroupListsItsSubcommands) {
  for (const char* group : {"map", "mpc", "race", "car", "track", "validate"}) {
    const auto r = pitwall(group);
    EXPECT_EQ(r.code, 2) << group;
    EXPECT_NE(r.out.find("a subcommand is required"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("unknown command"), std::string::npos) << r.out;
    const auto help = pitwall(std::string(group) + " --help");
    EXPECT_EQ(help.code, 0) << group;
    EXPECT_NE(help.out.find(std::string("  ") + group + " "), std::string::npos) << help.out;
  }
  const auto r = pitwall("map");
  for (const char* c : {"map build", "map show", "map plot"})
    EXPECT_NE(r.out.find(c), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("a map's metrics, ranges and provenance"), std::string::npos) << r.out;
  const auto typo = pitwall("map shw");
  EXPECT_EQ(typo.code, 2);
  EXPECT_NE(typo.out.find("did you mean 'map show'?"), std::string::npos) << typo.out;
}

TEST(Cli, MistypedCommandsAndFlagsSayWhatWasMeant) {
  auto r = pitwall("plna");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("unknown command 'plna': did you mean 'plan'?"), std::string::npos) << r.out;
  r = pitwall("lap --track bahrain --method qss --mas-kg 800");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--mas-kg: unknown flag for 'pitwall lap': did you mean '--mass-kg'?"),
            std::string::npos)
      << r.out;
  r = pitwall("plan --lpas 57");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("did you mean '--laps'?"), std::string::npos) << r.out;
  // Nothing close: no guess.
  r = pitwall("lap --zzzzzzzz 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out.find("did you mean"), std::string::npos) << r.out;
}

TEST(Cli, ErrorsAreJsonOnStdoutWithFormatJson) {
  using pitwall::testing::run_cli;
  using pitwall::testing::Stderr;
  auto r = run_cli("lap --track bahrain --method qss --step-m -1 --format json", Stderr::kSeparate);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "");
  auto e = nlohmann::json::parse(r.out).at("error");
  EXPECT_EQ(e.at("command"), "lap");
  EXPECT_EQ(e.at("exit_code"), 2);
  ASSERT_EQ(e.at("problems").size(), 1u);
  EXPECT_EQ(e["problems"][0].at("field"), "--step-m");
  EXPECT_NE(e["problems"][0].at("limit").get<std::string>().find("step_m"), std::string::npos) << e;
  r = run_cli("plna --format=json", Stderr::kSeparate);
  EXPECT_EQ(r.code, 2);
  e = nlohmann::json::parse(r.out).at("error");
  EXPECT_NE(e.at("message").get<std::string>().find("did you mean 'plan'?"), std::string::npos);
  r = run_cli("mpc --format json", Stderr::kSeparate);
  EXPECT_EQ(r.code, 2);
  e = nlohmann::json::parse(r.out).at("error");
  EXPECT_EQ(e["problems"][0].at("limit"), "one of: step, simulate");
}

TEST(Cli, AMistypedTrackIsBlamedOnTrack) {
  // With the laps given, the race looks its maps up by the track: that lookup names the flag.
  for (const char* c :
       {"plan --track bahrein", "plan --track bahrein --laps 57", "sweep --track bahrein --laps 57",
        "mpc simulate --track bahrein --laps 57", "map show --track bahrein"}) {
    const auto r = pitwall(c);
    EXPECT_EQ(r.code, 2) << c;
    EXPECT_NE(r.out.find("--track: no built-in tracks named 'bahrein'"), std::string::npos)
        << c << "\n"
        << r.out;
    EXPECT_EQ(r.out.find("\ntrack:"), std::string::npos) << c << "\n" << r.out;
    // Said once, however many maps the race looks up.
    EXPECT_EQ(r.out.find("no built-in tracks"), r.out.rfind("no built-in tracks")) << r.out;
    EXPECT_EQ(r.out.find("--laps"), std::string::npos) << c << "\n" << r.out;
  }
  // A racing line that is not there: without --laps the race distance was looked up by the
  // file's name alone, and the missing distance blamed on --laps.
  const auto r = pitwall("plan --track /nonexistent/Sakir.csv");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--track: no such file"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("--laps"), std::string::npos) << r.out;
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
