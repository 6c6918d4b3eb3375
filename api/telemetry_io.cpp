#include "api/telemetry_io.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "api/content_hash.hpp"
#include "engine/model/error.hpp"

namespace pitwall::api {
namespace {

using engine::FieldProblem;
using engine::InputError;

constexpr double kMpsPerKph = 1.0 / 3.6;
// A bad file usually breaks the same way on many lines: the first few say enough.
constexpr std::size_t kMaxProblems = 10;

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// One CSV record: comma-separated, fields optionally in double quotes ("" inside is a quote),
// as pandas writes them.
std::vector<std::string> split_csv(std::string_view line) {
  std::vector<std::string> out;
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(std::string(trim(field)));
      field.clear();
    } else {
      field += c;
    }
  }
  out.push_back(std::string(trim(field)));
  return out;
}

// The whole text as a finite double, or nullopt.
std::optional<double> parse_double(std::string_view s) {
  s = trim(s);
  if (s.empty()) return std::nullopt;
  if (s.front() == '+') s.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

// pandas timedelta text "D days HH:MM:SS[.ffffff]" (as FastF1's CSVs hold it), or seconds.
std::optional<double> parse_time_s(std::string_view s) {
  s = trim(s);
  const auto days_at = s.find(" days ");
  if (days_at == std::string_view::npos) {
    const auto day_at = s.find(" day ");  // pandas writes "1 day" for exactly one
    if (day_at == std::string_view::npos) return parse_double(s);
  }
  const auto space = s.find(' ');
  const auto days = parse_double(s.substr(0, space));
  const auto clock_at = s.rfind(' ');
  const std::string_view clock = s.substr(clock_at + 1);
  if (!days || *days < 0.0 || std::floor(*days) != *days) return std::nullopt;
  const auto c1 = clock.find(':');
  const auto c2 = clock.find(':', c1 == std::string_view::npos ? c1 : c1 + 1);
  if (c1 == std::string_view::npos || c2 == std::string_view::npos) return std::nullopt;
  const auto h = parse_double(clock.substr(0, c1));
  const auto m = parse_double(clock.substr(c1 + 1, c2 - c1 - 1));
  const auto sec = parse_double(clock.substr(c2 + 1));
  if (!h || !m || !sec || *h < 0.0 || *m < 0.0 || *m >= 60.0 || *sec < 0.0 || *sec >= 60.0) {
    return std::nullopt;
  }
  return *days * 86400.0 + *h * 3600.0 + *m * 60.0 + *sec;
}

class Problems {
 public:
  explicit Problems(std::string source) : source_(std::move(source)) {}
  void add(std::size_t line, const std::string& message, const std::string& limit) {
    add_field(line == 0 ? source_ : source_ + ":" + std::to_string(line), message, limit);
  }
  void add_field(const std::string& field, const std::string& message, const std::string& limit) {
    ++count_;
    if (list_.size() < kMaxProblems) list_.push_back({field, message, limit});
  }
  bool any() const { return count_ > 0; }
  [[noreturn]] void raise() {
    if (count_ > list_.size()) {
      list_.push_back(
          {source_, "and " + std::to_string(count_ - list_.size()) + " more problems", ""});
    }
    throw InputError(std::move(list_));
  }
  void raise_if_any() {
    if (any()) raise();
  }

 private:
  std::string source_;
  std::vector<FieldProblem> list_;
  std::size_t count_ = 0;
};

}  // namespace

Telemetry read_telemetry_csv(std::string_view text, const std::string& source,
                             const std::string& name) {
  Problems problems(source);
  if (text.size() > kTelemetryMaxBytes) {
    problems.add(0, "is " + std::to_string(text.size()) + " bytes",
                 "at most " + std::to_string(kTelemetryMaxBytes) + " bytes (one lap)");
    problems.raise();
  }
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte-order mark

  // Lines, numbered as a text editor numbers them (the header is line 1).
  std::vector<std::pair<std::size_t, std::string_view>> lines;
  std::size_t number = 0;
  for (std::size_t at = 0; at <= text.size();) {
    auto end = text.find('\n', at);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(at, end - at);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++number;
    if (!trim(line).empty()) lines.emplace_back(number, line);
    at = end + 1;
  }
  if (lines.empty()) {
    problems.add(0, "is empty", "a FastF1 telemetry CSV with a header line");
    problems.raise();
  }

  const auto header = split_csv(lines.front().second);
  auto column = [&](const char* wanted) -> std::optional<std::size_t> {
    const auto it = std::find(header.begin(), header.end(), wanted);
    if (it == header.end()) return std::nullopt;
    return static_cast<std::size_t>(std::distance(header.begin(), it));
  };
  const auto time_col = column("Time");
  const auto distance_col = column("Distance");
  const auto speed_col = column("Speed");
  const auto source_col = column("Source");
  for (const auto& [col, label] : {std::pair{time_col, "Time"}, std::pair{distance_col, "Distance"},
                                   std::pair{speed_col, "Speed"}}) {
    if (!col) {
      problems.add_field(
          source + ": column " + label,
          "is missing (line " + std::to_string(lines.front().first) + " is the header)",
          "columns Time, Distance (m) and Speed (km/h), in any order");
    }
  }
  problems.raise_if_any();

  Telemetry out;
  out.source = source;
  out.sha256 = sha256_hex(text);
  out.flavour = source_col ? "source-column" : "merged";
  out.lap.name = name;
  double max_distance_m = -1.0;
  double last_time_s = 0.0;
  // The line of each kept sample, for the checks between consecutive samples.
  std::vector<std::size_t> sample_lines;

  for (std::size_t k = 1; k < lines.size(); ++k) {
    const auto [line_no, line] = lines[k];
    const auto fields = split_csv(line);
    ++out.rows;
    if (fields.size() != header.size()) {
      problems.add(line_no,
                   "has " + std::to_string(fields.size()) + " fields, the header " +
                       std::to_string(header.size()),
                   std::to_string(header.size()) + " comma-separated fields");
      continue;
    }
    bool use = true;
    if (source_col) {
      const std::string& s = fields[*source_col];
      if (s != "car" && s != "pos" && s != "interpolation") {
        problems.add(line_no, "Source is '" + s + "'", "car | pos | interpolation");
        continue;
      }
      use = s == "car";
    }
    const auto t = parse_time_s(fields[*time_col]);
    const auto d = parse_double(fields[*distance_col]);
    if (!t) {
      problems.add(line_no, "Time '" + fields[*time_col] + "' is not a time",
                   "seconds, or pandas timedelta text like 0 days 00:01:32.090000");
    }
    if (!d) {
      problems.add(line_no, "Distance '" + fields[*distance_col] + "' is not a finite number",
                   "metres along the lap");
    }
    if (!t || !d) continue;
    max_distance_m = std::max(max_distance_m, *d);
    last_time_s = *t;
    if (!use) continue;
    const auto v = parse_double(fields[*speed_col]);
    if (!v) {
      problems.add(line_no, "Speed '" + fields[*speed_col] + "' is not a finite number", "km/h");
      continue;
    }
    if (*v < 0.0 || *v > kTelemetrySpeedMaxKph) {
      problems.add(line_no, "Speed is " + fmt::format("{:.6g}", *v) + " km/h",
                   "0 <= Speed <= " + fmt::format("{:.6g}", kTelemetrySpeedMaxKph) + " km/h");
      continue;
    }
    if (!sample_lines.empty()) {
      const double d0 = out.lap.distance_m.back();
      const double t0 = out.lap.time_s.back();
      const std::string previous = " (line " + std::to_string(sample_lines.back()) + ": ";
      if (!(*d > d0)) {
        problems.add(line_no,
                     "Distance " + fmt::format("{:.6g}", *d) +
                         " m is not above the previous sample's" + previous +
                         fmt::format("{:.6g}", d0) + " m)",
                     "Distance increasing from sample to sample");
      } else if (*d - d0 > kTelemetryMaxGapM) {
        problems.add(line_no,
                     "Distance jumps " + fmt::format("{:.6g}", *d - d0) +
                         " m from the previous sample" + previous + fmt::format("{:.6g}", d0) +
                         " m)",
                     "at most " + fmt::format("{:.6g}", kTelemetryMaxGapM) +
                         " m between consecutive samples");
      }
      if (!(*t > t0)) {
        problems.add(line_no,
                     "Time " + fmt::format("{:.6g}", *t) + " s is not after the previous sample's" +
                         previous + fmt::format("{:.6g}", t0) + " s)",
                     "Time increasing from sample to sample");
      }
    }
    sample_lines.push_back(line_no);
    out.lap.time_s.push_back(*t);
    out.lap.distance_m.push_back(*d);
    out.lap.speed_mps.push_back(*v * kMpsPerKph);
  }
  problems.raise_if_any();

  const std::size_t n = out.lap.time_s.size();
  const std::string which = source_col ? " (rows with Source == car)" : "";
  if (n < kTelemetryMinSamples) {
    problems.add(0, "has " + std::to_string(n) + " samples" + which,
                 "at least " + std::to_string(kTelemetryMinSamples) + " samples (one full lap)");
    problems.raise();
  }
  out.lap.measured_length_m = max_distance_m;
  out.lap.lap_time_s = last_time_s;
  // The samples must cover the whole lap: no long unmeasured stretch at its start or end.
  if (out.lap.distance_m.front() > kTelemetryMaxGapM) {
    problems.add(sample_lines.front(),
                 "the first sample is at Distance " +
                     fmt::format("{:.6g}", out.lap.distance_m.front()) +
                     " m, so the lap's start is not measured",
                 "at most " + fmt::format("{:.6g}", kTelemetryMaxGapM) + " m from the start line");
  }
  if (max_distance_m - out.lap.distance_m.back() > kTelemetryMaxGapM) {
    problems.add(sample_lines.back(),
                 "the last sample is at Distance " +
                     fmt::format("{:.6g}", out.lap.distance_m.back()) + " m, the lap is " +
                     fmt::format("{:.6g}", max_distance_m) + " m long",
                 "at most " + fmt::format("{:.6g}", kTelemetryMaxGapM) + " m from the finish line");
  }
  if (!(out.lap.lap_time_s > 0.0) || out.lap.lap_time_s < out.lap.time_s.back()) {
    problems.add(
        lines.back().first,
        "the lap time (the last row's Time) is " + fmt::format("{:.6g}", out.lap.lap_time_s) + " s",
        "> 0 and not before the last sample's " + fmt::format("{:.6g}", out.lap.time_s.back()) +
            " s");
  }
  problems.raise_if_any();
  return out;
}

Telemetry read_telemetry_file(const std::filesystem::path& path, const std::string& field) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(field, "no such file '" + path.string() + "'", "a FastF1 telemetry CSV file");
  }
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kTelemetryMaxBytes) {
    throw InputError(path.string(), "is " + std::to_string(size) + " bytes",
                     "at most " + std::to_string(kTelemetryMaxBytes) + " bytes (one lap)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) {
    throw InputError(field, "cannot read '" + path.string() + "'", "a readable file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return read_telemetry_csv(text.str(), path.string(), path.filename().string());
}

}  // namespace pitwall::api
