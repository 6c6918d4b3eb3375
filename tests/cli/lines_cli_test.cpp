// The race laps of every public racing line (api::race_laps_of) and `pitwall validate lines`
// (api/lines_validation, cli/cmd_validate): the race distance each count makes on its line, the
// command's table on two short lines in every format, its markdown page, bad flags (exit 2,
// naming the flag and the limit, before any solve) and the published page.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/lap_use_case.hpp"
#include "api/track_io.hpp"
#include "tests/support/run_cli.hpp"
#include "tests/support/text.hpp"
#include "unlisted_line.hpp"

namespace pitwall {
namespace {

using testing::read_file;

namespace fs = std::filesystem;
using nlohmann::json;
using testing::run_cli;

const fs::path kLines = fs::path(PITWALL_SHARED_DIR) / "tracks" / "racelines";

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, sep)) out.push_back(cell);
  return out;
}

std::vector<std::string> line_names() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(kLines))
    if (e.path().extension() == ".csv") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

// The counts the laps must be (the Grand Prix of each circuit; the 305 km rule for the three
// that held none), written out here independently of the table in api/lap_use_case.cpp.
const std::map<std::string, int> kGrandPrixLaps = {
    {"Austin", 56},     {"BrandsHatch", 75}, {"Budapest", 70},     {"Catalunya", 66},
    {"Hockenheim", 67}, {"IMS", 73},         {"Melbourne", 58},    {"MexicoCity", 71},
    {"Montreal", 70},   {"Monza", 53},       {"Nuerburgring", 60}, {"Sakhir", 57},
    {"SaoPaulo", 71},   {"Sepang", 56},      {"Shanghai", 56},     {"Silverstone", 52},
    {"Sochi", 53},      {"Spa", 44},         {"Spielberg", 71},    {"Suzuka", 53},
    {"YasMarina", 55},  {"Zandvoort", 72}};
const std::set<std::string> kNoGrandPrix = {"MoscowRaceway", "Norisring", "Oschersleben"};

TEST(RaceLaps, EveryPublicLineHasItsRaceDistance) {
  const auto names = line_names();
  ASSERT_EQ(names.size(), 25u);
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    const auto laps = api::race_laps_of(name);
    ASSERT_TRUE(laps.has_value());
    const api::KnownRaceLaps* entry = api::race_laps_entry(name);
    ASSERT_NE(entry, nullptr);
    EXPECT_EQ(entry->laps, *laps);
    const double length_m =
        api::resolve_track((kLines / (name + ".csv")).string(), 5.0, "track").length_m;
    const double race_m = *laps * length_m;
    if (kNoGrandPrix.count(name)) {
      // The Sporting Regulations' rule: the fewest laps exceeding 305 km on this line.
      EXPECT_EQ(entry->basis, api::RaceLapsBasis::kRaceDistance);
      EXPECT_GT(race_m, api::kRaceDistanceM);
      EXPECT_LT(race_m, api::kRaceDistanceM + length_m);
    } else {
      ASSERT_EQ(kGrandPrixLaps.count(name), 1u);
      EXPECT_EQ(entry->basis, api::RaceLapsBasis::kGrandPrix);
      EXPECT_EQ(*laps, kGrandPrixLaps.at(name));
      // A Grand Prix is the fewest laps over 305 km on the official layout; the racing lines
      // cut the corners (1-4 % shorter), and two ran on other layouts (the notes say so).
      EXPECT_GT(race_m, 285e3);
      EXPECT_LT(race_m, 310e3);
      EXPECT_EQ(entry->note.empty(), name != "IMS" && name != "BrandsHatch");
    }
    EXPECT_FALSE(entry->event.empty());
  }
  // Every entry is a shared line (and the built-ins are its aliases).
  for (const auto& entry : api::known_race_laps()) {
    bool found = false;
    for (const auto& name : names) found = found || api::race_laps_entry(name) == &entry;
    EXPECT_TRUE(found) << entry.names[0];
  }
}

TEST(RaceLaps, LookupIsCaseInsensitiveWithAliases) {
  EXPECT_EQ(api::race_laps_of("bahrain"), 57);
  EXPECT_EQ(api::race_laps_of("SAKHIR"), 57);
  EXPECT_EQ(api::race_laps_of("spa"), 44);
  EXPECT_EQ(api::race_laps_of("Spa-Francorchamps"), 44);
  EXPECT_EQ(api::race_laps_of("norisring"), 135);
  EXPECT_EQ(api::race_laps_of("YASMARINA"), 55);
  EXPECT_FALSE(api::race_laps_of("Unlisted").has_value());
  EXPECT_FALSE(api::race_laps_of("").has_value());
}

// ---- pitwall validate lines on the two shortest lines, at 10 m.

const std::string kTwoLines = "validate lines --lines Norisring,Oschersleben --step-m 10 --quiet";
const std::vector<std::string> kColumns = {"line",
                                           "length_km",
                                           "race_laps",
                                           "race_laps_basis",
                                           "race_km",
                                           "min_radius_m",
                                           "lap_time_a_s",
                                           "lap_time_b_s",
                                           "delta_lap_time_s",
                                           "top_speed_a_kph",
                                           "top_speed_b_kph",
                                           "dt_dmass_a_s_per_kg",
                                           "dt_dmass_b_s_per_kg",
                                           "dt_dfuel_a_s_per_mj",
                                           "dt_dfuel_b_s_per_mj",
                                           "status_a",
                                           "status_b",
                                           "solve_a_s",
                                           "solve_b_s"};

TEST(ValidateLines, JsonAndMarkdownOnTwoLines) {
  const fs::path md = fs::temp_directory_path() / ("lines-" + std::to_string(::getpid()) + ".md");
  const auto r =
      run_cli(kTwoLines + " --format json --out " + md.string(), testing::Stderr::kDiscarded);
  ASSERT_EQ(r.code, 0) << r.out;
  const json d = json::parse(r.out);
  EXPECT_EQ(d["cars"]["a"], "f1-2021-public");
  EXPECT_EQ(d["cars"]["b"], "f1-2021");
  ASSERT_EQ(d["lines"].size(), 2u);
  EXPECT_EQ(d["lines"][0]["name"], "Norisring");
  EXPECT_EQ(d["lines"][1]["name"], "Oschersleben");
  for (const auto& l : d["lines"]) {
    SCOPED_TRACE(l["name"].get<std::string>());
    EXPECT_EQ(l["race_laps"], api::race_laps_of(l["name"].get<std::string>()).value());
    EXPECT_EQ(l["race_laps_basis"], "305 km rule");
    EXPECT_GT(l["race_distance_km"].get<double>(), 305.0);
    for (const char* who : {"a", "b"}) {
      const json& lap = l[who];
      ASSERT_TRUE(lap["converged"].get<bool>()) << lap["reason"];
      // A lap on a line of 2.3-3.7 km at F1 pace, at the nominal allocation of the line.
      EXPECT_GT(lap["lap_time_s"].get<double>(), 30.0);
      EXPECT_LT(lap["lap_time_s"].get<double>(), 90.0);
      EXPECT_GT(lap["top_speed_kph"].get<double>(), 200.0);
      EXPECT_TRUE(lap["dt_dmass_s_per_kg"].is_number());
      EXPECT_TRUE(lap["dt_dfuel_s_per_mj"].is_number());
      EXPECT_GT(lap["solve_time_s"].get<double>(), 0.0);
      EXPECT_NEAR(lap["fuel_mj"].get<double>() * l["race_laps"].get<int>(), 110.0 * 43.44, 1.0);
    }
    EXPECT_NEAR(l["delta_lap_time_s"].get<double>(),
                l["b"]["lap_time_s"].get<double>() - l["a"]["lap_time_s"].get<double>(), 1e-9);
  }
  EXPECT_TRUE(d["failures"].empty());
  // The same lap as `pitwall lap` on that line: one use case.
  const auto lap = run_cli("lap --track " + (kLines / "Norisring.csv").string() +
                               " --car f1-2021 --step-m 10 --format json",
                           testing::Stderr::kDiscarded);
  ASSERT_EQ(lap.code, 0);
  EXPECT_NEAR(json::parse(lap.out)["lap_time_s"].get<double>(),
              d["lines"][0]["b"]["lap_time_s"].get<double>(), 1e-9);

  const std::string page = read_file(md);
  fs::remove(md);
  EXPECT_NE(page.find("# Nominal laps on the public racing lines"), std::string::npos);
  EXPECT_NE(page.find("Car A `f1-2021-public`, car B `f1-2021`"), std::string::npos);
  EXPECT_NE(page.find("`pitwall validate lines --car-a f1-2021-public --car-b f1-2021 --lines "
                      "Norisring,Oschersleben --step-m 10 --out "),
            std::string::npos);
  EXPECT_NE(page.find("| line | length [km] | race laps | race [km] | min radius [m] | T A [s] | "
                      "T B [s] |"),
            std::string::npos);
  EXPECT_NE(page.find("| Norisring | 2.260 | 135 (305 km) | 305.1 |"), std::string::npos);
  EXPECT_NE(page.find("| Oschersleben | 3.632 | 84 (305 km) | 305.1 |"), std::string::npos);
}

TEST(ValidateLines, CsvAndTableHaveTheColumns) {
  auto r = run_cli(kTwoLines + " --format csv", testing::Stderr::kDiscarded);
  ASSERT_EQ(r.code, 0) << r.out;
  std::stringstream csv(r.out);
  std::string header, row;
  std::getline(csv, header);
  EXPECT_EQ(split(header, ','), kColumns);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(csv, row))
    if (!row.empty() && row.find(',') != std::string::npos) rows.push_back(split(row, ','));
  ASSERT_EQ(rows.size(), 2u) << r.out;
  for (const auto& cells : rows) {
    ASSERT_EQ(cells.size(), kColumns.size());
    EXPECT_EQ(cells[15], "optimal");
    EXPECT_EQ(cells[16], "optimal");
  }
  EXPECT_EQ(rows[0][0], "Norisring");
  EXPECT_EQ(rows[0][2], "135");

  // Every column with --wide (by default the table keeps within 120 characters).
  r = run_cli(kTwoLines + " --wide", testing::Stderr::kDiscarded);
  ASSERT_EQ(r.code, 0) << r.out;
  std::stringstream table(r.out);
  std::string title, head;
  std::getline(table, title);
  std::getline(table, head);
  EXPECT_EQ(title, "lines");
  std::stringstream words(head);
  std::vector<std::string> got;
  for (std::string w; words >> w;) got.push_back(w);
  EXPECT_EQ(got, kColumns);
}

TEST(ValidateLines, BadFlagsNameTheFlagAndLimit) {
  struct Bad {
    std::string args, flag, limit;
  };
  const std::vector<Bad> cases = {
      {"--lines Nowhere", "--lines", "one of Austin, BrandsHatch"},
      {"--lines Monza,", "--lines", "comma-separated line names"},
      {"--lines Monza,,Spa", "--lines", "comma-separated line names"},
      {"--lines Norisring --car-a nosuchcar", "--car-a", "f1-2021"},
      {"--lines Norisring --car-b nosuchcar", "--car-b", "f1-2021"},
      {"--lines Norisring --step-m 0.1", "--step-m", "0.5 <= step_m <= 50"},
      {"--lines Norisring --time-limit-s 0", "--time-limit-s", "0 < time_limit_s <= 3600"},
      {"--lines Norisring --out /proc/no/such/page.md", "--out", "a writable file"},
      {"--lines-dir /nonexistent-racelines", "--lines-dir", "a folder of racing-line CSV files"},
      {"--lines-dir " + test::unlisted_line_dir().string(), "--lines-dir",
       "a line named as one of: austin"},
  };
  for (const auto& c : cases) {
    const auto r = run_cli("validate lines " + c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.flag), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.limit), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_EQ(r.out.find("[1/"), std::string::npos) << "solved before refusing: " << c.args;
  }
}

// ---- The published page: every line, both cars, linked from docs/validation.md.

TEST(ValidateLines, PublishedPageCoversEveryLine) {
  const fs::path docs = fs::path(PITWALL_SOURCE_DIR) / "docs";
  const std::string page = read_file(docs / "validation-lines.md");
  ASSERT_FALSE(page.empty());
  EXPECT_NE(page.find("`pitwall validate lines --car-a f1-2021-public --car-b f1-2021 --out "
                      "docs/validation-lines.md`"),
            std::string::npos);
  EXPECT_NE(page.find("Car A `f1-2021-public`, car B `f1-2021`"), std::string::npos);
  for (const auto& name : line_names()) {
    const std::string row = "| " + name + " | ";
    EXPECT_NE(page.find(row), std::string::npos) << name;
    EXPECT_NE(page.find("| " + name + " | " + std::to_string(*api::race_laps_of(name)) + " | "),
              std::string::npos)
        << name;
  }
  const std::string validation = read_file(docs / "validation.md");
  EXPECT_NE(validation.find("## 8. Nominal laps on the public racing lines"), std::string::npos);
  EXPECT_NE(validation.find("[validation-lines.md](validation-lines.md)"), std::string::npos);
}

}  // namespace
}  // namespace pitwall
