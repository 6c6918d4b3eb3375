#pragma once
// `pitwall validate lines`: the nominal lap of two cars on every public racing line (a car
// identified on one track must hold on the others), as a table with the race laps
// (race_laps_of), lap time, top speed, dT/dm, dT/dΔE_f, solver status and solve time, written
// as a markdown page (docs/validation-lines.md, linked from docs/validation.md).
//
// Every lap is the lap use case's (run_lap, the same as `pitwall lap --track LINE.csv --car
// CAR`), at the nominal allocation (nominal_lap). A lap that does not converge is reported with
// the solver's reason, the QSS lap and the free-fuel lap of the same car on the same line, so
// the table's notes say why. All solves run one after another in this process (Ipopt 3.11.9 +
// MUMPS is not thread-safe).
//
// Report document: cars {a, b}, regulations, lines_dir, step_m, command,
//   lines [{name, file, length_m, race_laps, race_laps_basis, race_laps_event, race_distance_km,
//     min_radius_m, note, a, b, delta_lap_time_s}], each of a and b {car, status, converged,
//     reason, warnings, lap_time_s, top_speed_kph, dt_dmass_s_per_kg, dt_dfuel_s_per_mj,
//     fuel_mj, mass_kg, iterations, solve_time_s, diagnosis | null}, failures [..], files [..].
// Table "lines": one row per line, the two cars side by side.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "api/report.hpp"

namespace pitwall::api {

// The public racing lines the build knows: shared_dir() / "tracks" / "racelines".
std::filesystem::path default_lines_dir();

// How each input is named in errors (the CLI's flags).
struct LinesValidationFields {
  std::string car_a = "car_a";
  std::string car_b = "car_b";
  std::string regulations = "regulations";
  std::string lines_dir = "lines_dir";
  std::string lines = "lines";
  std::string out = "out";
  std::string step_m = "step_m";
  std::string time_limit_s = "time_limit_s";
};

struct LinesValidationRequest {
  std::string car_a = "f1-2021-public";
  std::string car_b = "f1-2021";
  std::string regulations = "f1-2014-2021";
  std::string lines_dir;               // empty: default_lines_dir()
  std::vector<std::string> lines;      // line names (file stems) to run; empty: every *.csv
  std::string out_file;                // the markdown page to write; empty: none
  double step_m = 5.0;                 // sample spacing of the lap solves
  std::optional<double> time_limit_s;  // per solve; default: the solver's (30 s)
  std::function<void(const std::string&)> progress;  // one line per solve (may be empty)
  LinesValidationFields fields;
};

// Runs both cars on every line. Bad input (unknown car, missing or empty lines folder, a line
// of unknown race laps, a --lines name not in the folder, unwritable output) throws
// engine::InputError naming the field and the limit, before any solve. A lap that does not
// converge is a row of the table (status and reason), not an exception.
Report validate_lines(const LinesValidationRequest& request);

// The names of the failed laps ("<line> <car>: <status>: <reason>"); empty when all converged.
std::vector<std::string> lines_failures(const Report& report);

}  // namespace pitwall::api
