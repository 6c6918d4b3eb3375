#pragma once
// Measured laps from FastF1 `get_telemetry()` CSV exports, for `pitwall car fit` and
// `pitwall car check` (docs/car-fit.md). Two flavours are met in practice, told apart by their
// header (columns are found by name, in any order):
//   with a `Source` column: `Time` as pandas timedelta text ("0 days 00:01:32.090000"), `Brake`
//     True/False. The samples are the `Source == car` rows (the `pos` rows are interpolations of
//     them); the `interpolation` rows are the lap's start and end, so the lap's measured length
//     is the largest Distance of all rows and its time the last row's Time.
//   without one: `Time` in seconds, `Brake` 0/1, car and position samples merged; every row is a
//     sample.
// Time (s), Distance (m) and Speed (km/h) are read; Speed becomes m/s. Anything the fit cannot
// trust is refused with an engine::InputError naming the file and CSV line (or the column) and
// the limit: a missing column, an unparsable or non-finite number, an unknown Source, distance or
// time not increasing, a gap of more than kTelemetryMaxGapM between consecutive samples (or at
// the lap's ends), fewer than kTelemetryMinSamples samples, a speed outside 0-400 km/h.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "engine/ident/car_fit.hpp"

namespace pitwall::api {

inline constexpr double kTelemetryMaxGapM = 50.0;
inline constexpr std::size_t kTelemetryMinSamples = 200;
inline constexpr double kTelemetrySpeedMaxKph = 400.0;
// Inline telemetry (a request body) and files alike: a FastF1 lap is 100-200 kB.
inline constexpr std::size_t kTelemetryMaxBytes = 4u << 20;

struct Telemetry {
  engine::ident::MeasuredLap lap;  // lap.name: the file name (or the request's name)
  std::string source;              // how errors name it: the path, or "request body: ..."
  std::string sha256;              // of the file's bytes (api/content_hash.hpp)
  std::string flavour;             // "source-column" or "merged"
  std::size_t rows = 0;            // data rows of the file
};

// `text` is the CSV; `source` names it in errors ("<source>:<line>"), `name` is the lap's name.
Telemetry read_telemetry_csv(std::string_view text, const std::string& source,
                             const std::string& name);
// Reads the file; `field` names the input when the file cannot be read (e.g. "--telemetry").
Telemetry read_telemetry_file(const std::filesystem::path& path, const std::string& field);

}  // namespace pitwall::api
