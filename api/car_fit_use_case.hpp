#pragma once
// The "car fit" and "car check" use cases (pitwall car fit | check, POST /v1/cars/fits):
// identify a car's envelope (Duhr et al. 2023, eqs. 48-50) and drag (17) from measured laps
// (engine/ident/car_fit.hpp), or compare a given car with measured laps without fitting.
// docs/car-fit.md describes inputs, report and errors.
//
// Inputs: one or more FastF1 telemetry CSVs (api/telemetry_io.hpp), each with the conditions it
// was driven at (mass, Delta E_b, E_b,init: required, checked against the car's and the rules'
// limits), the line they were driven on (a built-in track or a racing-line CSV, as `pitwall
// lap`), the start car and regulations, the parameters to fit.
//
// Report document (keys carry units):
//   kind ("car_fit" | "car_check"), converged, status, reason, warnings,
//   car: the fitted car in the data/cars format with its "provenance" (null unless converged;
//     check: the car checked, without provenance), car_file (written file or null),
//   provenance: {format, telemetry [{file, sha256, flavour, rows, samples, measured_length_m,
//     lap_time_s}], line {name, source, sha256, length_m, step_m}, conditions [{lap, mass_kg,
//     battery_mj, battery_init_mj}], start_car {name, source, sha256}, regulations {name,
//     source, sha256}, parameters [{name, start, step1, fitted, std_error}], alignment [{lap,
//     distance_scale, shift_m, correlation}], metrics {...}, stages [...], options {...},
//     software, solver {...}},
//   parameters, alignment, stages, metrics (as in provenance),
//   laps [{lap, name, conditions, start {comparison}, fitted {comparison}}] (check: "car"), a
//     comparison being {speed_rms_kph, speed_bias_kph, top_speed_measured_kph,
//     top_speed_model_kph, lap_time_measured_s, lap_time_model_s, lap_time_delta_s, corners
//     [{number, s_m, measured_kph, model_kph, delta_kph}], trace {s_m, measured_kph,
//     model_kph}},
//   plot_files [..] (with a plot), notes [..].
// Tables: summary, parameters (fit), per lap the comparison and its corners, stages (fit).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/report.hpp"

namespace pitwall::api {

// One measured lap and the conditions it was driven at. Each field is named in errors by its
// *_field: flags for the CLI, JSON paths for a request body.
struct CarFitLapInput {
  std::string telemetry_file;                // a FastF1 CSV file, or
  std::optional<std::string> telemetry_csv;  // its text (a request body)
  std::string name;                          // the inline lap's name (default "lap <i>")
  std::optional<double> mass_kg;             // car, driver and fuel during the lap
  std::optional<double> battery_mj;          // Delta E_b (39) of the lap, < 0 discharges
  std::optional<double> battery_init_mj;     // E_b,init (38), at the lap's start
  bool overtake = false;                     // a lap with Overtake (2026 C5.2.8(ii), C5.2.10)
  std::string telemetry_field = "telemetry";
  std::string mass_field = "mass_kg";
  std::string battery_field = "battery_mj";
  std::string battery_init_field = "battery_init_mj";
  std::string overtake_field = "overtake";
};

struct CarFitRequestFields {
  std::string laps = "laps";
  std::string track = "track";
  std::string car = "car";
  std::string regulations = "regulations";
  std::string parameters = "fit";
  std::string step_m = "step_m";
  std::string name = "name";
  std::string out = "out";
  std::string plot = "plot";
  std::string time_limit_s = "time_limit_s";
  std::string straight_mode_zones = "straight_mode_zones";
};

struct CarFitRequest {
  std::vector<CarFitLapInput> laps;  // 1..kCarFitMaxLaps
  std::string track;                 // built-in name (data/tracks) or a track / racing-line file
  // The active-aero zones (2026 B7.1) of another description of the same circuit: a built-in
  // track or a track JSON file whose straight_mode_zones are mapped onto the line by lap
  // fraction (s x line length / its length). Empty: the line's own zones (a racing line has
  // none).
  std::string straight_mode_zones;
  std::string car = "f1-2021";  // the start car (fit) or the car checked (check)
  std::string regulations = "f1-2014-2021";
  // fit only: names as engine::ident::fit_parameter_from_string; empty: the default set.
  std::vector<std::string> parameters;
  double step_m = 5.0;    // the line's sampling, the lap NLP's step
  std::string name;       // fit: the fitted car's name; empty: "<start car>-fit"
  std::string out_file;   // fit: write the fitted car here (only when the fit converged)
  std::string plot_file;  // write the speed plot here and the g-g diagram beside it (-gg.svg)
  bool nlp = true;        // false: refine on the QSS lap only (fast; no lap NLP stage)
  std::optional<double> time_limit_s;  // wall-clock limit of each lap solve (default 30 s)
  // Called at each stage's start and after each refinement iteration (may be empty).
  std::function<void(const std::string& stage, int iteration, double cost)> on_progress;
  CarFitRequestFields fields;
};

inline constexpr std::size_t kCarFitMaxLaps = 8;
inline constexpr double kTelemetryLineMismatchMax = 0.03;  // |telemetry / line length - 1|

// Bad input throws engine::InputError naming the request's fields and the limits. A fit that
// does not converge is not an exception: the document says "converged": false with status and
// reason, no car file is written, and car_fit_failure() returns the reason (the CLI exits 1).
Report run_car_fit(const CarFitRequest& request);
Report run_car_check(const CarFitRequest& request);
std::string car_fit_failure(const Report& report);
// Everything run_car_fit (fit) or run_car_check checks before solving: the request, the files,
// the telemetry, the conditions. Throws engine::InputError; cheap (no solve), so a server can
// answer bad input at once instead of as a failed job.
void check_car_fit_request(const CarFitRequest& request, bool fit);

// A request body: {"track": "bahrain", "car": "f1-2021", "regulations": "f1-2014-2021",
//   "laps": [{"name": "lap56", "telemetry_csv": "<CSV text>", "mass_kg": 760,
//   "battery_mj": -2, "battery_init_mj": 4, "overtake": false}, ...],
//   "straight_mode_zones": "bahrain", "fit": ["c1", ...] (fit only),
//   "name": "w12-fit" (fit only), "step_m": 5, "nlp": true, "time_limit_s": 30}.
// `check` refuses the fit-only keys. Unknown fields, wrong types and out-of-range values are
// InputErrors naming "<source>: <field>".
CarFitRequest car_fit_request_from_json(const nlohmann::json& body, const std::string& source,
                                        bool check);

}  // namespace pitwall::api
