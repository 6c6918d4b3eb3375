#pragma once
// The lap request: what `pitwall lap` and the server's lap endpoint ask for, as the front ends
// parse it (flags, a JSON body). Its limited members are the engine's tables: the track
// sampling (engine/model/track_sampling.hpp), a lap's inputs and a solve's budget
// (engine/lap/lap_limits.hpp) and the race's laps (engine/race/race_limits.hpp); api/lap_resolve
// checks them for every front end.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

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
  std::string fuel_mj = "fuel_mj";
  std::string battery_mj = "battery_mj";
  std::string battery_init_mj = "battery_init_mj";
  std::string variant = "variant";
  std::string laps = "laps";
  std::string time_limit_s = "time_limit_s";
  std::string compare_fuel_mj = "compare.fuel_mj";
  std::string compare_battery_mj = "compare.battery_mj";
  std::string compare_mass_kg = "compare.mass_kg";
  std::string plot = "plot";
  std::string overtake = "overtake";
};

// A lap's parameters; each omitted one takes the nominal value (for a compare lap: the main
// lap's value).
struct LapParameters {
  std::optional<double> fuel_mj;          // Delta E_f
  std::optional<double> battery_mj;       // Delta E_b, > 0 charges the store
  std::optional<double> mass_kg;          // car, driver and fuel
  std::optional<double> battery_init_mj;  // E_b,init (matters with battery path bounds)
  bool fuel_free = false;                 // no Delta E_f: the free-fuel lap (fuel_mj unset)
};

struct LapRequest {
  std::string track;  // built-in name (data/tracks) or a track / racing-line file
  std::string car = "f1-2021";
  std::string regulations = "f1-2014-2021";
  std::string method = "nlp";  // nlp | qss
  double step_m = 5.0;         // sample spacing along the racing line
  // The lap's parameters (nlp: all four; qss: mass only); omitted: nominal (nominal_lap).
  std::optional<double> fuel_mj;  // Delta E_f
  // The free-fuel lap ("fuel_mj": "free", --fuel-mj free; fuel_mj unset): (36) dropped, only
  // the fuel-flow limit (27) bounds the fuel, and the lap burns what makes it fastest.
  bool fuel_free = false;
  std::optional<double> battery_mj;       // Delta E_b, > 0 charges the store
  std::optional<double> mass_kg;          // car, driver and fuel
  std::optional<double> battery_init_mj;  // E_b,init (matters with battery path bounds)
  std::string variant = "nominal";     // nominal | bounds | in-lap | out-lap | in-lap-bounds | ...
  std::optional<int> laps;             // race laps for the nominal fuel; default the track's
  std::optional<double> time_limit_s;  // solver wall-clock limit per solve (default 30 s)
  // 2026 B7.2, C5.2.8(ii), C5.2.10: a lap with Overtake (the Overtake deploy curve and the
  // recharge bonus); nlp only, and only under rules that have an Overtake curve. A compare lap
  // has the main lap's.
  bool overtake = false;
  // A second lap to compare with (Fig. 5's two scenarios): omitted parameters are the main
  // lap's. Adds the "compare" column, document member and the accumulated time difference.
  std::optional<LapParameters> compare;
  std::string plot_file;  // nlp: write the Fig. 5 plot (SVG) here; empty: none (not from JSON)
  bool trajectory_table = false;  // add the per-node table to the report's tables
  // Inline documents (a request body may carry a whole car or rule set): used instead of the
  // names above when present.
  std::optional<engine::Car> car_inline;
  std::optional<engine::Regulations> regulations_inline;
  LapRequestFields fields;
};

// The value of fuel_mj (and --fuel-mj) that asks for the free-fuel lap, and what the summary
// table shows for its allocation.
inline constexpr const char* kFreeFuel = "free";
inline constexpr const char* kFreeFuelLabel = "free (flow limit only)";

// A request body: {"track": "bahrain", "car": "f1-2021" | {car document},
// "regulations": name | {regulations document}, "method": "nlp" | "qss", "step_m": 5,
// "fuel_mj": 80 | "free" | null, "battery_mj": 0 | null, "mass_kg": 807 | null,
// "battery_init_mj": 2 | null, "variant": "nominal", "laps": 57 | null,
// "time_limit_s": 30 | null, "overtake": false, "compare": {"fuel_mj" (also "free"), "battery_mj",
// "mass_kg"} | null, "trajectory_table": false}; only "track" is required. Unknown fields, wrong
// types and out-of-range values are InputErrors naming "<source>: <field>".
LapRequest lap_request_from_json(const nlohmann::json& body, const std::string& source);

}  // namespace pitwall::api
