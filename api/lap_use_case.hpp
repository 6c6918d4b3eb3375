#pragma once
// The "lap" use case: simulate one flying lap of a track with a car under a regulation set,
// and report it (pitwall lap, and later the server's lap endpoint).
//
// Report document (keys carry units):
//   method, track {name, length_m, step_m, samples}, car, regulations, mass_kg,
//   lap_time_s, top_speed_mps, top_speed_kph, average_speed_kph,
//   fuel_mj, fuel_kg, es_to_k_mj, k_to_es_mj, mgu_h_mj, battery_delta_mj  (DC energies, QSS:
//   unlimited energy, so the per-lap limits may be exceeded; see notes),
//   limits {fuel_power_max_w, engine_power_max_w, mgu_k_harvest_max_w, r_wg},
//   corners [{number, s_m, v_mps, v_kph}]   (apexes: local speed minima),
//   trajectory {s_m, v_mps, t_s, p_f_w, p_k_w, p_h_w, p_brake_w}   (per sample),
//   notes [..]
// Tables: "summary" (quantity, value) and "corners"; "trajectory" only on request.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "api/report.hpp"
#include "engine/model/car.hpp"
#include "engine/model/regulations.hpp"

namespace pitwall::api {

// How each input is named in errors: flags for the CLI, JSON paths for a request body.
struct LapRequestFields {
  std::string track = "track";
  std::string car = "car";
  std::string regulations = "regulations";
  std::string method = "method";
  std::string step_m = "step_m";
  std::string mass_kg = "mass_kg";
};

struct LapRequest {
  std::string track;  // built-in name (data/tracks) or a track / racing-line file
  std::string car = "f1-2021";
  std::string regulations = "f1-2014-2021";
  std::string method = "qss";
  double step_m = 5.0;  // sample spacing along the racing line
  // Total mass for the lap (car, driver and fuel). Default: the car's mass plus half the race
  // fuel allowance (the tank capacity when the rules set no allowance), as in a mid-race lap.
  std::optional<double> mass_kg;
  bool trajectory_table = false;  // add the per-sample table to the report's tables
  // Inline documents (a request body may carry a whole car or rule set): used instead of the
  // names above when present.
  std::optional<engine::Car> car_inline;
  std::optional<engine::Regulations> regulations_inline;
  LapRequestFields fields;
};

inline constexpr double kStepMinM = 0.5;
inline constexpr double kStepMaxM = 50.0;

// Throws engine::InputError naming the request's fields for bad input.
Report run_lap(const LapRequest& request);

// A request body: {"track": "bahrain", "car": "f1-2021" | {car document},
// "regulations": name | {regulations document}, "method": "qss", "step_m": 5,
// "mass_kg": 807 | null, "trajectory_table": false}; only "track" is required. Unknown
// fields, wrong types and out-of-range values are InputErrors naming "<source>: <field>".
LapRequest lap_request_from_json(const nlohmann::json& body, const std::string& source);

}  // namespace pitwall::api
