// FastF1 telemetry CSVs (api/telemetry_io.hpp): both flavours of the shared real laps are read
// with the right sample counts, lengths and lap times, and every kind of bad file is refused
// with an error naming the file, the line or column, and the limit.
#include "api/telemetry_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "api/content_hash.hpp"
#include "engine/model/error.hpp"

namespace pitwall::api {
namespace {

namespace fs = std::filesystem;

const fs::path kShared = fs::path(PITWALL_SHARED_DIR) / "telemetry";
const fs::path k2021 = kShared / "bahrain-2021-race-lap56.csv";
const fs::path k2026 = kShared / "sakhir-2026-test-fastest-lap.csv";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string f; std::getline(s, f, ',');) out.push_back(f);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

std::string unsplit(const std::vector<std::string>& fields) {
  std::string out;
  for (std::size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + fields[i];
  return out;
}

std::size_t column(const std::string& header, const std::string& name) {
  const auto h = split(header);
  for (std::size_t i = 0; i < h.size(); ++i)
    if (h[i] == name) return i;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

// The 2026 file (every row a sample) with one field of one line (1-based, as the errors count)
// replaced.
std::string with_field(const std::string& text, std::size_t line, const std::string& name,
                       const std::string& value) {
  auto lines = lines_of(text);
  auto fields = split(lines[line - 1]);
  fields[column(lines[0], name)] = value;
  lines[line - 1] = unsplit(fields);
  return join(lines);
}

// The error's text (all problems), or "" when the text is read.
std::string error_of(const std::string& text, const std::string& source = "lap.csv") {
  try {
    read_telemetry_csv(text, source, "lap.csv");
  } catch (const engine::InputError& e) {
    return e.what();
  }
  return "";
}

void expect_has(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in:\n" << text;
}

TEST(Telemetry, Reads2021FileWithSourceColumnUsingCarRowsOnly) {
  const auto t = read_telemetry_file(k2021, "--telemetry");
  EXPECT_EQ(t.flavour, "source-column");
  EXPECT_EQ(t.rows, 805u);
  EXPECT_EQ(t.lap.time_s.size(), 383u);
  EXPECT_EQ(t.lap.distance_m.size(), 383u);
  EXPECT_EQ(t.lap.speed_mps.size(), 383u);
  // Length and lap time from the interpolation rows (lap start and end).
  EXPECT_NEAR(t.lap.measured_length_m, 5400.0019, 1e-3);
  EXPECT_NEAR(t.lap.lap_time_s, 92.09, 1e-9);
  // The first car sample: 0 days 00:00:00.034000, 2.797 m, 284 km/h.
  EXPECT_NEAR(t.lap.time_s.front(), 0.034, 1e-9);
  EXPECT_NEAR(t.lap.distance_m.front(), 2.7966666666666704, 1e-9);
  EXPECT_NEAR(t.lap.speed_mps.front(), 284.0 / 3.6, 1e-9);
  EXPECT_EQ(t.lap.name, "bahrain-2021-race-lap56.csv");
  EXPECT_EQ(t.sha256, sha256_hex(slurp(k2021)));
  // Top speed 297 km/h before T1 (the file's README).
  double top = 0.0;
  for (double v : t.lap.speed_mps) top = std::max(top, v);
  EXPECT_NEAR(top * 3.6, 297.0, 1.0);
}

TEST(Telemetry, Reads2026FileWithSecondsAndNoSourceColumnUsingEveryRow) {
  const auto t = read_telemetry_file(k2026, "--telemetry");
  EXPECT_EQ(t.flavour, "merged");
  EXPECT_EQ(t.rows, 723u);
  EXPECT_EQ(t.lap.time_s.size(), 723u);
  EXPECT_NEAR(t.lap.measured_length_m, 5350.9678, 1e-3);
  EXPECT_NEAR(t.lap.lap_time_s, 93.669, 1e-9);
  EXPECT_NEAR(t.lap.speed_mps.front(), 293.64435289858335 / 3.6, 1e-9);
  EXPECT_EQ(t.sha256, sha256_hex(slurp(k2026)));
}

TEST(Telemetry, ColumnOrderDoesNotMatter) {
  // Distance and Speed swapped, and a CRLF file: the same lap.
  const auto lines = lines_of(slurp(k2026));
  const std::size_t d = column(lines[0], "Distance"), v = column(lines[0], "Speed");
  std::string text;
  for (const auto& line : lines) {
    auto f = split(line);
    std::swap(f[d], f[v]);
    text += unsplit(f) + "\r\n";
  }
  const auto a = read_telemetry_file(k2026, "--telemetry");
  const auto b = read_telemetry_csv(text, "swapped.csv", "swapped.csv");
  EXPECT_EQ(a.lap.distance_m, b.lap.distance_m);
  EXPECT_EQ(a.lap.speed_mps, b.lap.speed_mps);
  EXPECT_EQ(a.lap.lap_time_s, b.lap.lap_time_s);
}

TEST(Telemetry, MissingFileNamesTheFlag) {
  try {
    read_telemetry_file("/nonexistent/lap.csv", "--telemetry");
    FAIL() << "read a missing file";
  } catch (const engine::InputError& e) {
    EXPECT_EQ(e.problems().at(0).field, "--telemetry");
    expect_has(e.what(), "/nonexistent/lap.csv");
  }
}

TEST(Telemetry, MissingColumnIsNamed) {
  auto lines = lines_of(slurp(k2026));
  auto header = split(lines[0]);
  header[column(lines[0], "Speed")] = "Velocity";
  lines[0] = unsplit(header);
  const auto e = error_of(join(lines));
  expect_has(e, "lap.csv: column Speed");
  expect_has(e, "is missing");
  expect_has(e, "columns Time, Distance (m) and Speed (km/h)");
}

TEST(Telemetry, UnparsableNumbersNameTheLineAndColumn) {
  const auto text = slurp(k2026);
  auto e = error_of(with_field(text, 12, "Speed", "fast"));
  expect_has(e, "lap.csv:12: Speed 'fast' is not a finite number");
  e = error_of(with_field(text, 40, "Distance", "nan"));
  expect_has(e, "lap.csv:40: Distance 'nan' is not a finite number");
  e = error_of(with_field(text, 41, "Time", "1:02"));
  expect_has(e, "lap.csv:41: Time '1:02' is not a time");
  expect_has(e, "pandas timedelta");
  // The timedelta flavour: a broken clock.
  const auto t2021 = slurp(k2021);
  auto lines = lines_of(t2021);
  auto f = split(lines[2]);
  f[column(lines[0], "Time")] = "0 days 00:61:00";
  lines[2] = unsplit(f);
  expect_has(error_of(join(lines)), "lap.csv:3: Time '0 days 00:61:00' is not a time");
}

TEST(Telemetry, DistanceNotIncreasingIsRefused) {
  const auto text = slurp(k2026);
  const auto lines = lines_of(text);
  // Line 100 gets line 98's distance.
  const std::string earlier = split(lines[97])[column(lines[0], "Distance")];
  const auto e = error_of(with_field(text, 100, "Distance", earlier));
  expect_has(e, "lap.csv:100: Distance");
  expect_has(e, "is not above the previous sample's (line 99");
  expect_has(e, "Distance increasing from sample to sample");
}

TEST(Telemetry, GapOfMoreThan50mIsRefused) {
  // Drop 12 rows (~8 per second at up to 90 m/s): a gap far above 50 m.
  auto lines = lines_of(slurp(k2026));
  lines.erase(lines.begin() + 200, lines.begin() + 212);
  const auto e = error_of(join(lines));
  expect_has(e, "lap.csv:201: Distance jumps");
  expect_has(e, "at most 50 m between consecutive samples");
}

TEST(Telemetry, FewerThan200SamplesIsRefused) {
  // The first 150 rows of the 2026 lap: consecutive samples, too few of them.
  const auto lines = lines_of(slurp(k2026));
  const std::vector<std::string> some(lines.begin(), lines.begin() + 151);
  const auto e = error_of(join(some));
  expect_has(e, "lap.csv: has 150 samples");
  expect_has(e, "at least 200 samples");
}

TEST(Telemetry, SpeedOutside0To400KphIsRefused) {
  const auto text = slurp(k2026);
  auto e = error_of(with_field(text, 50, "Speed", "401"));
  expect_has(e, "lap.csv:50: Speed is 401 km/h");
  expect_has(e, "0 <= Speed <= 400 km/h");
  e = error_of(with_field(text, 51, "Speed", "-3"));
  expect_has(e, "lap.csv:51: Speed is -3 km/h");
}

TEST(Telemetry, TimeNotIncreasingIsRefused) {
  const auto text = slurp(k2026);
  const auto e = error_of(with_field(text, 300, "Time", "1.5"));
  expect_has(e, "lap.csv:300: Time 1.5 s is not after the previous sample's (line 299");
  expect_has(e, "Time increasing from sample to sample");
}

TEST(Telemetry, UnknownSourceAndRaggedRowsAreRefused) {
  auto lines = lines_of(slurp(k2021));
  auto f = split(lines[5]);
  f[column(lines[0], "Source")] = "radio";
  lines[5] = unsplit(f);
  lines[8] += ",extra";
  const auto e = error_of(join(lines));
  expect_has(e, "lap.csv:6: Source is 'radio'");
  expect_has(e, "car | pos | interpolation");
  expect_has(e, "lap.csv:9: has 19 fields, the header 18");
}

TEST(Telemetry, OnlyTheCarRowsAreCheckedAsSamples) {
  // A pos row's speed is not a sample: out of range there is not an error, on a car row it is.
  const auto text = slurp(k2021);
  auto lines = lines_of(text);
  const std::size_t src = column(lines[0], "Source"), v = column(lines[0], "Speed");
  std::size_t pos_line = 0, car_line = 0;
  for (std::size_t i = 10; i < lines.size() && (!pos_line || !car_line); ++i) {
    const auto s = split(lines[i])[src];
    if (s == "pos" && !pos_line) pos_line = i;
    if (s == "car" && !car_line) car_line = i;
  }
  auto pos = split(lines[pos_line]);
  pos[v] = "999";
  lines[pos_line] = unsplit(pos);
  EXPECT_EQ(error_of(join(lines)), "");
  auto car = split(lines[car_line]);
  car[v] = "999";
  lines[car_line] = unsplit(car);
  expect_has(error_of(join(lines)), "lap.csv:" + std::to_string(car_line + 1) + ": Speed is 999");
}

TEST(Telemetry, UnmeasuredStartOrEndOfTheLapIsRefused) {
  // The 2026 lap without its first 13 rows (~1.3 s at ~290 km/h): the first sample is ~100 m
  // past the start line.
  auto lines = lines_of(slurp(k2026));
  lines.erase(lines.begin() + 1, lines.begin() + 14);
  const auto e = error_of(join(lines));
  expect_has(e, "the first sample is at Distance");
  expect_has(e, "at most 50 m from the start line");
}

TEST(Telemetry, EmptyTextIsRefused) {
  expect_has(error_of(""), "lap.csv: is empty");
}

}  // namespace
}  // namespace pitwall::api
