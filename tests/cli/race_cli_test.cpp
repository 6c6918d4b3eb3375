// pitwall plan | sweep | mpc step | mpc simulate end to end on the real binary: the three
// formats, the plots, exit codes (2 bad input naming the flag and its limit).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "tests/api/race_api_support.hpp"

namespace pitwall::race_api_test {
namespace {

using nlohmann::json;

std::string maps() {
  const auto& f = map_files();
  return " --map " + f.normal + " --in-lap-map " + f.in_lap + " --out-lap-map " + f.out_lap;
}

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(RaceCli, PlanJsonTableCsvAndPlot) {
  const auto svg = map_files().dir / "plan.svg";
  CliRun r =
      pitwall("plan --track bahrain --laps 57 --format json --plot " + svg.string() + maps());
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_TRUE(d["optimal"]["race_time_s"].is_number());
  EXPECT_TRUE(d["heuristic"]["race_time_s"].is_number());
  EXPECT_EQ(d["optimal"]["laps"].size(), 57u);
  EXPECT_TRUE(d["optimal"]["laps"][0].contains("battery_start_mj"));
  EXPECT_GT(d["gain_s"].get<double>(), 0.0);
  const std::string plot = read(svg);
  EXPECT_NE(plot.find("<svg"), std::string::npos);
  EXPECT_NE(plot.find("ΔT_race"), std::string::npos);

  r = pitwall("plan --laps 57" + maps());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("race summary"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("race-time gain"), std::string::npos) << r.out;

  // CSV: one table, the laps (the main one), or the summary with --table.
  r = pitwall("plan --laps 57 --pit-laps 10,35 --format csv" + maps());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("lap,kind,optimal_fuel_mj,", 0), 0u) << r.out.substr(0, 600);
  EXPECT_EQ(r.out.find('#'), std::string::npos) << r.out.substr(0, 600);
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 58) << r.out.substr(0, 600);
  EXPECT_NE(r.out.find("\n10,in_lap,"), std::string::npos) << r.out.substr(0, 600);
  r = pitwall("plan --laps 57 --pit-laps 10,35 --format csv --table summary" + maps());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("quantity,optimal,heuristic,heuristic_minus_optimal\n", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("\nrace_time_s (map),"), std::string::npos) << r.out;
}

TEST(RaceCli, BadInputExitsTwoNamingTheFlagAndLimit) {
  struct Case {
    std::string args, flag, limit;
  };
  const std::vector<Case> cases = {
      {"plan --laps 0", "--laps", "1 <= laps <= 200"},
      {"plan --laps 2.5", "--laps", "1 <= laps <= 200"},
      // The step's limit is the track sampling's, as for a request body's step_m.
      {"plan --laps 57 --step-m 0.1", "--step-m", "0.5 <= step_m <= 50"},
      {"plan --laps 57 --fuel-kg 111", "--fuel-kg", "<= 110 kg"},
      {"plan --laps 57 --fuel-kg 60", "--fuel-kg", ">= 88"},
      {"plan --laps 57 --battery-init-mj 5", "--battery-init-mj", "4 MJ"},
      {"plan --laps 57 --pit-laps 57", "--pit-laps", "1..56"},
      {"plan --laps 57 --pit-laps 10,x", "--pit-laps", "whole numbers"},
      {"sweep --laps 57 --from-kg 100 --to-kg 120", "--to-kg", "<= 110 kg"},
      {"sweep --laps 57 --points 1", "--points", "2 <= points"},
      {"sweep --laps 57 --points 202", "--points", "2 <= points <= 201"},
      {"sweep --laps 57 --points 2.5", "--points", "2 <= points <= 201"},
      {"plan --laps 57 --post-evaluate --jobs 0", "--jobs", "1 <= jobs <= 256"},
      {"mpc step --laps 57 --lap 3 --fuel-used-mj 160 --battery-mj 4.5", "--battery-mj", "4 MJ"},
      {"mpc step --laps 57 --lap 60 --fuel-used-mj 160 --battery-mj 3", "--lap", "1..57"},
      {"mpc step --laps 57", "--fuel-used-mj", "is required"},
      {"race direct --laps 2 --direct-step-m 0.1", "--direct-step-m", "0.5 < step <= 50 m"},
      {"race direct --laps 2 --time-limit-s 0", "--time-limit-s", "0 < time limit"},
      {"race direct --laps 0", "--laps", "1 <= laps <= 200"},
  };
  for (const auto& c : cases) {
    const CliRun r = pitwall(c.args + maps());
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.flag + ":"), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.limit), std::string::npos) << c.args << "\n" << r.err;
  }
  // A map built for another track.
  const CliRun r = pitwall("plan --laps 57 --map " + map_files().spa);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--map: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'spa'"), std::string::npos) << r.err;
  // Pit stops without in-lap maps: which map, and how to build it.
  const CliRun m = pitwall("plan --laps 57 --pit-laps 10 --map " + map_files().normal);
  EXPECT_EQ(m.code, 2);
  EXPECT_NE(m.err.find("--in-lap-map: "), std::string::npos) << m.err;
  EXPECT_NE(m.err.find("pitwall map build --track bahrain --variant in-lap"), std::string::npos)
      << m.err;
}

// The full-race NLP on two laps at 20 m against Problem 1 on the synthetic maps: JSON, the
// per-lap table and Fig. 11.
TEST(RaceCli, RaceDirectAgainstProblem1) {
  const auto svg = map_files().dir / "fig11.svg";
  const CliRun r = pitwall(
      "race direct --track bahrain --laps 2 --direct-step-m 20 --format json "
      "--plot " +
      svg.string() + maps());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("mass iteration 1"), std::string::npos) << r.err;  // progress
  const json d = json::parse(r.out);
  EXPECT_TRUE(d["ok"].get<bool>()) << d["failure"];
  EXPECT_EQ(d["direct"]["status"], "optimal");
  ASSERT_EQ(d["direct"]["laps"].size(), 2u);
  EXPECT_EQ(d["direct"]["step_m"], 20.0);
  EXPECT_TRUE(d["problem1"]["race_time_s"].is_number());
  EXPECT_EQ(d["comparison"]["laps"].size(), 2u);
  EXPECT_NEAR(d["comparison"]["direct_race_time_s"].get<double>(),
              d["direct"]["laps"][0]["lap_time_s"].get<double>() +
                  d["direct"]["laps"][1]["lap_time_s"].get<double>(),
              1e-6);
  EXPECT_TRUE(std::filesystem::exists(svg));
}

TEST(RaceCli, SweepMpcStepAndSimulate) {
  const auto dir = map_files().dir;
  CliRun r = pitwall(
      "sweep --laps 57 --from-kg 95 --to-kg 110 --points 4 --no-refine --format json "
      "--plot " +
      (dir / "sweep.svg").string() + maps());
  ASSERT_EQ(r.code, 0) << r.err;
  json d = json::parse(r.out);
  EXPECT_EQ(d["points"].size(), 4u);
  EXPECT_TRUE(d["refinement"].empty());
  EXPECT_NE(read(dir / "sweep.svg").find("<svg"), std::string::npos);

  { std::ofstream(dir / "events.json") << R"({"pit_stops": [{"in_lap": 30}]})"; }
  r = pitwall(
      "mpc step --laps 57 --lap 20 --fuel-used-mj 1620 --battery-mj 3.2 --format json "
      "--events " +
      (dir / "events.json").string() + maps());
  ASSERT_EQ(r.code, 0) << r.err;
  d = json::parse(r.out);
  EXPECT_TRUE(d["targets"]["fuel_mj"].is_number());
  EXPECT_EQ(d["plan"]["laps"].size(), 38u);
  EXPECT_EQ(d["plan"]["laps"][10]["kind"], "in_lap");

  { std::ofstream(dir / "bad-events.json") << R"({"pit_stops": [{"in_lap": 70}]})"; }
  r = pitwall("mpc step --laps 57 --lap 20 --fuel-used-mj 1620 --battery-mj 3.2 --events " +
              (dir / "bad-events.json").string() + maps());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad-events.json: pit_stops/0/in_lap"), std::string::npos) << r.err;

  r = pitwall("mpc simulate --laps 57 --format csv --plot " + (dir / "mpc.svg").string() + maps());
  ASSERT_EQ(r.code, 0) << r.err;
  // One table, the laps: a header and 57 rows.
  EXPECT_EQ(r.out.rfind("lap,kind,overridden,mpc_fuel_mj,", 0), 0u) << r.out.substr(0, 600);
  EXPECT_EQ(r.out.find('#'), std::string::npos) << r.out.substr(0, 600);
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 58) << r.out.substr(0, 600);
  EXPECT_NE(read(dir / "mpc.svg").find("non-causal"), std::string::npos);
}

TEST(RaceCli, EveryRaceCommandHasHelp) {
  for (const char* c : {"plan", "sweep", "mpc step", "mpc simulate"}) {
    const CliRun r = pitwall(std::string(c) + " --help");
    EXPECT_EQ(r.code, 0) << c;
    EXPECT_NE(r.out.find("--format"), std::string::npos) << c;
    EXPECT_NE(r.out.find("--track"), std::string::npos) << c;
  }
}

}  // namespace
}  // namespace pitwall::race_api_test
