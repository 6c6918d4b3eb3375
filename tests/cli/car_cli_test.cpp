// pitwall car fit / car check end to end on bad input: exit code 2 and the file, line and
// limit named. (The fit itself is exercised by the server job test, with "nlp": false.)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/support/run_cli.hpp"

namespace {

namespace fs = std::filesystem;

const std::string k2021 =
    (fs::path(PITWALL_SHARED_DIR) / "telemetry" / "bahrain-2021-race-lap56.csv").string();
const std::string kConditions = " --mass-kg 760 --battery-mj -2 --battery-init-mj 4";

using pitwall::testing::pitwall;

void expect_has(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in:\n" << text;
}

fs::path temp_file(const std::string& name, const std::string& text) {
  const auto dir = fs::temp_directory_path() / ("pitwall-car-cli-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

TEST(CarCli, BadTelemetryFileExitsTwoNamingLineAndLimit) {
  std::ifstream in(k2021);
  std::stringstream text;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (n == 20) {
      // The Speed column (7th) of line 20 made unparsable.
      std::stringstream fields(line);
      std::string f, out;
      for (int c = 1; std::getline(fields, f, ','); ++c)
        out += (c > 1 ? "," : "") + (c == 7 ? "x" : f);
      line = out;
    }
    text << line << "\n";
  }
  const auto bad = temp_file("bad.csv", text.str());
  const auto r = pitwall("car fit --telemetry " + bad.string() + " --track bahrain" + kConditions);
  EXPECT_EQ(r.code, 2) << r.out;
  expect_has(r.out, "invalid input");
  expect_has(r.out, bad.string() + ":20: Speed 'x' is not a finite number");
}

TEST(CarCli, MissingTelemetryAndConditionsNameTheFlags) {
  auto r = pitwall("car fit --track bahrain" + kConditions);
  EXPECT_EQ(r.code, 2);
  expect_has(r.out, "--telemetry: is required");
  r = pitwall("car fit --telemetry " + k2021 + " --track bahrain --battery-mj -2");
  EXPECT_EQ(r.code, 2);
  expect_has(r.out, "--mass-kg: is required");
  expect_has(r.out, "--battery-init-mj: is required");
}

TEST(CarCli, ConditionsOutsideTheCarsAndRulesLimitsAreRefused) {
  const auto r = pitwall("car fit --telemetry " + k2021 +
                         " --track bahrain --mass-kg 700 --battery-mj -5 --battery-init-mj 4.5");
  EXPECT_EQ(r.code, 2) << r.out;
  expect_has(r.out, "--mass-kg: is 700 kg; car 'f1-2021' weighs 752 kg empty");
  expect_has(r.out, "752 <= mass_kg <= 862");
  expect_has(r.out, "--battery-mj: is -5 MJ");
  expect_has(r.out, "-4 <= battery_mj <= 4");
  expect_has(r.out, "--battery-init-mj: is 4.5 MJ");
}

TEST(CarCli, UnknownFitParameterAndTelemetryOfAnotherCircuitAreRefused) {
  auto r =
      pitwall("car fit --telemetry " + k2021 + " --track bahrain --fit c1,cl_max" + kConditions);
  EXPECT_EQ(r.code, 2);
  expect_has(r.out, "--fit: unknown parameter 'cl_max'");
  expect_has(r.out, "d1_braking");
  // Spa is 7 km: the 5.4 km lap cannot have been driven there.
  r = pitwall("car fit --telemetry " + k2021 + " --track spa" + kConditions);
  EXPECT_EQ(r.code, 2) << r.out;
  expect_has(r.out, "measures the lap 5400 m long, line 'spa' is");
  expect_has(r.out, "within 3 % of the line's length");
}

TEST(CarCli, ConditionListsMustMatchTheTelemetryFiles) {
  const auto r = pitwall("car fit --telemetry " + k2021 + " --telemetry " + k2021 +
                         " --track bahrain --mass-kg 760,761,762 --battery-mj -2 "
                         "--battery-init-mj 4");
  EXPECT_EQ(r.code, 2);
  expect_has(r.out, "--mass-kg: has 3 values for 2 --telemetry files");
}

TEST(CarCli, CheckRefusesFitOnlyFlagsAndHasHelp) {
  EXPECT_EQ(
      pitwall("car check --telemetry " + k2021 + " --track bahrain --fit c1" + kConditions).code,
      2);
  for (const char* c : {"car fit", "car check"}) {
    const auto r = pitwall(std::string(c) + " --help");
    EXPECT_EQ(r.code, 0);
    expect_has(r.out, "--telemetry");
    expect_has(r.out, "--battery-init-mj");
  }
}

}  // namespace
