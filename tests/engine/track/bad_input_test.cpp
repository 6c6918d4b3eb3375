// Track loaders reject each kind of bad input with an error naming the file and line (or the
// JSON field) and the limit; the CLI exits non-zero with that message.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "api/track_io.hpp"
#include "api/track_json.hpp"
#include "engine/model/error.hpp"
#include "engine/track/line_track.hpp"
#include "engine/track/raceline.hpp"
#include "tests/support/run_cli.hpp"
#include "track_test_util.hpp"

namespace pitwall {
namespace {

using engine::InputError;
using engine::track::parse_raceline_csv;

// A valid line file: a circle of radius 100 m, 126 points (~5 m apart), lines 2..127.
std::vector<std::string> good_lines() {
  std::vector<std::string> lines;
  std::istringstream in(test::to_csv(test::circle_line(100.0, 126)));
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::string join(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  return text;
}

// Expects parse_raceline_csv to throw an InputError whose text contains every needle.
void expect_rejected(const std::string& text, const std::vector<std::string>& needles) {
  try {
    parse_raceline_csv(text, "bad.csv");
    ADD_FAILURE() << "accepted; expected an error with '" << needles.front() << "'";
  } catch (const InputError& e) {
    for (const auto& n : needles) {
      EXPECT_NE(std::string(e.what()).find(n), std::string::npos)
          << "missing '" << n << "' in: " << e.what();
    }
    EXPECT_FALSE(e.problems().empty());
  }
}

TEST(BadLine, GoodFileIsAccepted) {
  const auto line = parse_raceline_csv(join(good_lines()), "good.csv");
  EXPECT_EQ(line.size(), 126u);
  EXPECT_EQ(line.file_line.front(), 2u);
  EXPECT_FALSE(line.dropped_closing_repeat);
}

TEST(BadLine, NotClosed) {
  auto lines = good_lines();
  lines.resize(lines.size() - 5);  // a 30 m gap between the last point (line 122) and the first
  expect_rejected(join(lines), {"bad.csv:122", "not closed",
                                "limit: closing gap at most 2 x the median spacing"});
}

TEST(BadLine, ClosingRepeatOfTheFirstPointIsAccepted) {
  auto lines = good_lines();
  lines.push_back(lines[1]);
  const auto line = parse_raceline_csv(join(lines), "repeat.csv");
  EXPECT_EQ(line.size(), 126u);
  EXPECT_TRUE(line.dropped_closing_repeat);
}

TEST(BadLine, DuplicateConsecutivePoint) {
  auto lines = good_lines();
  lines.insert(lines.begin() + 10, lines[9]);  // line 11 repeats line 10
  expect_rejected(join(lines), {"bad.csv:11", "duplicates the point on line 10",
                                "limit: consecutive points at least"});
}

TEST(BadLine, DuplicateDistantPoint) {
  auto lines = good_lines();
  lines[59] = lines[19];  // line 60 repeats line 20
  expect_rejected(join(lines), {"bad.csv:60", "duplicates the point on line 20", "limit:"});
}

TEST(BadLine, NanAndInfiniteCells) {
  auto lines = good_lines();
  lines[29] = "12.5,nan";
  lines[40] = "inf,3";
  expect_rejected(join(lines),
                  {"bad.csv:30 column y_m: is NaN", "bad.csv:41 column x_m: is infinite",
                   "limit: a finite decimal number"});
}

TEST(BadLine, NonNumericAndEmptyCells) {
  auto lines = good_lines();
  lines[4] = "12.5,abc";
  lines[7] = ",3";
  expect_rejected(join(lines),
                  {"bad.csv:5 column y_m: 'abc' is not a number", "bad.csv:8 column x_m: is empty",
                   "limit: a finite decimal number"});
}

TEST(BadLine, TooFewPoints) {
  expect_rejected(test::to_csv(test::circle_line(5.0, 6)),
                  {"bad.csv: has 6 points", "limit: at least 10 points"});
}

TEST(BadLine, WrongColumns) {
  auto lines = good_lines();
  lines[0] = "# x_m,z_m";
  expect_rejected(join(lines), {"bad.csv:1: unknown column 'z_m'", "limit: x_m, y_m"});
  lines[0] = "# x_m";
  expect_rejected(join(lines), {"bad.csv:1: missing column 'y_m'"});
  lines[0] = "# x_m,y_m,x_m";
  expect_rejected(join(lines), {"bad.csv:1: column 'x_m' appears twice"});
  lines[0] = "# x_m,y_m,w_tr_right_m";
  expect_rejected(join(lines), {"bad.csv:1: track widths need both width columns"});
  lines = good_lines();
  lines[39] = "1,2,3";
  expect_rejected(join(lines), {"bad.csv:40: has 3 cells", "limit: 2 cells (x_m,y_m)"});
}

TEST(BadLine, MissingHeaderAndEmptyFile) {
  auto lines = good_lines();
  lines.erase(lines.begin());
  expect_rejected(join(lines), {"bad.csv:1: the first line must name the columns"});
  expect_rejected("\n\n", {"bad.csv: is empty"});
}

TEST(BadLine, WidthAndSlopeOutOfRange) {
  auto lines = good_lines();
  lines[0] = "# x_m,y_m,w_tr_right_m,w_tr_left_m,slope_rad";
  for (std::size_t i = 1; i < lines.size(); ++i) lines[i] += ",5,5,0.01";
  auto wide = lines;
  wide[10] = wide[10].substr(0, wide[10].find(",5,5")) + ",-1,5,0.01";
  expect_rejected(join(wide), {"bad.csv:11 column w_tr_right_m", "limit: 0 <= width <= 100 m"});
  auto steep = lines;
  steep[12] = steep[12].substr(0, steep[12].find(",5,5")) + ",5,5,0.5";
  expect_rejected(join(steep), {"bad.csv:13 column slope_rad", "limit: |slope| <= 0.35 rad"});
  // The valid version parses, and the slope reaches the sampled track.
  const auto line = parse_raceline_csv(join(lines), "slope.csv");
  EXPECT_TRUE(line.has_widths);
  EXPECT_TRUE(line.has_slope);
  const auto track = engine::track::track_from_line(line, "slope", {});
  EXPECT_NEAR(track.slope_rad[17], 0.01, 1e-12);
}

TEST(BadLine, CrLfAndCommentsAreAccepted) {
  std::string text;
  for (const auto& l : good_lines()) text += l + "\r\n";
  text += "# trailing comment\r\n";
  EXPECT_EQ(parse_raceline_csv(text, "crlf.csv").size(), 126u);
}

TEST(BadLine, PublicCenterlineWithWidthsParses) {
  const auto path = std::string(PITWALL_SHARED_DIR) + "/tracks/centerlines/Spa.csv";
  const auto line = api::read_line_file(path, "--track");
  EXPECT_TRUE(line.has_widths);
  EXPECT_EQ(line.size(), 1401u);
}

TEST(BadLine, MissingFileNamesTheField) {
  try {
    api::resolve_track("/nonexistent/x.csv", 5.0, "--track");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--track: no such file '/nonexistent/x.csv'"),
              std::string::npos)
        << e.what();
  }
  try {
    api::resolve_track("nurburgring-nordschleife", 5.0, "--track");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--track"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bahrain"), std::string::npos) << e.what();
  }
}

// Segment JSON is strict: every problem names the JSON path.
void expect_json_rejected(const std::string& text, const std::string& needle) {
  try {
    api::segments_from_json(nlohmann::json::parse(text), "x.json");
    ADD_FAILURE() << "accepted; expected '" << needle << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(BadSegmentJson, EachProblemNamesItsPath) {
  const std::string ok_segments =
      R"([{"kind": "straight", "length_m": 500},
          {"kind": "arc", "length_m": 314.159, "radius_m": 100, "turn": "left"},
          {"kind": "clothoid", "length_m": 20, "curvature_start_per_m": 0.01,
           "curvature_end_per_m": 0}])";
  const auto doc = [&](const std::string& extra, const std::string& segments) {
    return R"({"name": "t", )" + extra + R"("segments": )" + segments + "}";
  };
  EXPECT_NO_THROW(api::segments_from_json(nlohmann::json::parse(doc("", ok_segments)), "x.json"));
  expect_json_rejected(doc(R"("colour": "red", )", ok_segments),
                       "x.json: colour: is not a known field");
  expect_json_rejected(R"({"segments": [] })", "x.json: name: is missing");
  expect_json_rejected(doc("", R"([{"kind": "arc", "length_m": 10, "radius_m": 50}])"),
                       "x.json: segments/0/turn: is missing");
  expect_json_rejected(
      doc("", R"([{"kind": "arc", "length_m": 10, "radius_m": 2, "turn": "left"}])"),
      "x.json: segments/0/radius_m: radius 2");
  expect_json_rejected(doc("", R"([{"kind": "straight", "length_m": "long"}])"),
                       "x.json: segments/0/length_m: must be a number");
  expect_json_rejected(doc("", R"([{"kind": "hairpin", "length_m": 10}])"),
                       "x.json: segments/0/kind: unknown segment kind");
  expect_json_rejected(doc("", R"([{"kind": "straight", "length_m": 10, "radius_m": 3}])"),
                       "x.json: segments/0/radius_m: is not a known field");
  expect_json_rejected(doc(R"("length_m": 900, )", ok_segments), "x.json: length_m: is 900");
  expect_json_rejected(doc(R"("pit_entry_m": 800, )", ok_segments),
                       "x.json: pit_exit_m: is missing");
  expect_json_rejected(doc(R"("pit_entry_m": 800, "pit_exit_m": 900, )", ok_segments),
                       "x.json: pit_exit_m");
  expect_json_rejected(doc("", "{}"), "x.json: segments: must be an array");
  // A loop of 1e308 m would overflow every sample count taken of it.
  expect_json_rejected(doc("", R"([{"kind": "straight", "length_m": 1e308}])"),
                       "x.json: segments/0/length_m: length");
  expect_json_rejected(doc("", R"([{"kind": "straight", "length_m": 1e308}])"),
                       "length <= 100000 m");
  expect_json_rejected(
      doc("",
          R"([{"kind": "straight", "length_m": 60000}, {"kind": "straight", "length_m": 60000}])"),
      "x.json: segments: total length 120000 m is not allowed");
}

TEST(BadLine, LoopLongerThanAnyCircuit) {
  // Twelve points on a circle of 10 000 km: evenly spaced and closed, but no circuit.
  std::string csv = "x_m,y_m\n";
  for (int i = 0; i < 12; ++i) {
    const double a = 2.0 * 3.141592653589793 * i / 12.0;
    csv += std::to_string(1e7 * std::cos(a)) + "," + std::to_string(1e7 * std::sin(a)) + "\n";
  }
  expect_rejected(csv, {"bad.csv", "the loop is", "at most 100000 m"});
}

// Runs the CLI, returning its exit code and combined output.
int run_cli(const std::string& args, std::string& output) {
  auto r = testing::run_cli(args);
  output = std::move(r.out);
  return r.code;
}

class CliBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("pitwall-track-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const auto path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  std::filesystem::path dir_;
};

TEST_F(CliBadInput, ImportOfABadFileExitsNonZeroNamingFileAndLine) {
  auto lines = good_lines();
  lines.insert(lines.begin() + 10, lines[9]);
  const auto path = write("dup.csv", join(lines));
  std::string out;
  for (const char* format : {"table", "json", "csv"}) {
    EXPECT_NE(run_cli("track import " + path + " --format " + format, out), 0);
    EXPECT_NE(out.find(path + ":11"), std::string::npos) << out;
    // With --format json the error is a JSON object, its limit a member.
    EXPECT_NE(
        out.find(std::string(format) == "json" ? "\"limit\": \"consecutive points" : "limit:"),
        std::string::npos)
        << out;
  }
  EXPECT_NE(run_cli("track show " + path, out), 0);
  EXPECT_NE(run_cli("track derive " + path, out), 0);
  EXPECT_NE(run_cli("track import", out), 0);  // missing FILE
  EXPECT_NE(run_cli("track import " + write("ok.csv", join(good_lines())) + " --step-m 0", out), 0);
  EXPECT_NE(out.find("step_m"), std::string::npos) << out;
  EXPECT_NE(run_cli("track show bahrain --bogus 1", out), 0);
  EXPECT_NE(run_cli("track show bahrain --format xml", out), 0);
  EXPECT_NE(run_cli("track import " + path + " --pit-entry-m 100", out), 0);
}

TEST_F(CliBadInput, GoodFileImportsAndWritesSamples) {
  const auto path = write("ok.csv", join(good_lines()));
  const auto out_csv = (dir_ / "samples.csv").string();
  std::string out;
  ASSERT_EQ(
      run_cli("track import " + path + " --step-m 2 --out " + out_csv + " --format json", out), 0)
      << out;
  const auto doc = nlohmann::json::parse(out);
  EXPECT_NEAR(doc["length_m"].get<double>(), 2.0 * 126 * 100.0 * std::sin(M_PI / 126), 1e-3);
  std::ifstream in(out_csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "s_m,curvature_per_m,slope_rad");
  for (const char* cmd : {"track import --help", "track show --help", "track derive --help"}) {
    EXPECT_EQ(run_cli(cmd, out), 0);
    EXPECT_NE(out.find("--format"), std::string::npos);
  }
  for (const char* format : {"table", "json", "csv"}) {
    EXPECT_EQ(run_cli(std::string("track show bahrain --format ") + format, out), 0) << out;
  }
}

}  // namespace
}  // namespace pitwall
