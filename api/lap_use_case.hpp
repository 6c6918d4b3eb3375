#pragma once
// The "lap" use case: one flying lap of a track with a car under a regulation set (pitwall lap,
// and later the server's lap endpoint). Two methods:
//   nlp (default): the minimum-lap-time problem (Duhr et al. 2023, Problem 2, engine/lap) at the
//        lap's fuel allocation Delta E_f, battery allocation Delta E_b, mass m and initial battery
//        energy E_b,init; each omitted parameter takes its nominal value (nominal_lap below).
//   qss: full power, unlimited energy (engine/qss), the fast baseline.
//
// Report document, nlp (keys carry units; SI in trajectories, MJ / kW in summaries):
//   method, track {name, length_m, step_m, samples}, car, regulations, variant,
//   parameters {fuel_mj (a number, or "free" for the free-fuel lap), battery_mj, mass_kg,
//     battery_init_mj, sources {each: "nominal" or "requested"}}, nominal {race_laps, race_fuel_kg,
//     fuel_mj, battery_mj, mass_kg, battery_init_mj},
//   converged, status, reason, warnings, lap_time_s (null unless converged),
//   top_speed_kph, average_speed_kph, lift_and_coast_m (lift_and_coast_m below),
//   energy {fuel_mj, fuel_kg, es_to_k_mj, k_to_es_mj, mgu_h_mj, aux_mj, battery_delta_mj},
//   sensitivities {dt_dfuel_s_per_mj (null for the free-fuel lap), dt_dbattery_s_per_mj,
//     dt_dmass_s_per_kg} | null,
//   diagnostics {iterations, wall_time_s, ipopt_time_s, evaluation_time_s, variables,
//     constraints, warm_started, max_constraint_violation, complementarity_max_w,
//     mgu_k_split_max_w, penalty_s, fuel_residual_j (null for the free-fuel lap),
//     battery_residual_j, max_grip_usage},
//   corners [{number, s_m, v_mps, v_kph}]   (apexes: local speed minima),
//   trajectory {s_m, t_s, v_mps, p_f_w, p_e_w, p_k_w, p_h_w, p_b_w, e_f_j, e_b_j,
//     p_brake_front_w, p_brake_rear_w, r_wg, brake_balance_slack_w, grip_traction,
//     grip_braking}   (per node, n = track.samples; the lap closes at s = length_m),
//   compare {parameters, the same summary keys, delta_lap_time_s, trajectory}   (with a compare
//     lap), plot_file (with a plot), notes [..]
// Tables: "summary" (quantity, lap[, compare]) and "corners"; "trajectory" on request.
//
// Report document, qss: method, track, car, regulations, mass_kg, lap_time_s, top_speed_mps,
//   top_speed_kph, average_speed_kph, fuel_mj, fuel_kg, es_to_k_mj, k_to_es_mj, mgu_h_mj,
//   battery_delta_mj, limits {...}, corners, trajectory {s_m, v_mps, t_s, p_f_w, p_k_w, p_h_w,
//   p_brake_w}, notes.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/report.hpp"
#include "api/svg_plot.hpp"
#include "engine/lap/lap_problem.hpp"
#include "engine/lap/lap_solution.hpp"
#include "engine/model/car.hpp"
#include "engine/model/regulations.hpp"

namespace pitwall::api {

// ---- Nominal lap parameters (issue 3; the paper's §V nominal allocation).

// Race laps of the known tracks, the one place they are kept: every public racing line in
// ../shared/tracks/racelines (by its file name, e.g. "Monza") and the built-in tracks "bahrain"
// and "spa". Two rules, one per entry (KnownRaceLaps::basis):
//   Grand Prix: the laps of the circuit's Formula 1 Grand Prix (Bahrain 57 on 5.412 km, Spa 44
//     on 7.004 km, Monza 53, ...; Nuerburgring the 2020 Eifel GP, IMS the 2000-07 US GP,
//     BrandsHatch the 1986 British GP, YasMarina the 2009-20 Abu Dhabi GP of the line's layout).
//     Measured on a racing line, which cuts the corners and is 1-4 % shorter than the official lap,
//     the race is about 290-305 km.
//   Race distance: circuits that never held a Grand Prix (MoscowRaceway, Norisring,
//     Oschersleben) take the Sporting Regulations' rule, the fewest laps that exceed 305 km,
//     on the racing line's own length.
// Looked up by the track's name, case-insensitively, with the aliases "bahrain" = "sakhir" and
// "spa" = "spa-francorchamps"; nullopt when unknown (a track file of another name: pass the
// laps explicitly).
std::optional<int> race_laps_of(const std::string& track_name);

enum class RaceLapsBasis { kGrandPrix, kRaceDistance };
struct KnownRaceLaps {
  std::vector<std::string> names;  // lower case; the first is the racing line's file name
  int laps = 0;
  RaceLapsBasis basis = RaceLapsBasis::kGrandPrix;
  std::string event;  // the Grand Prix, or the 305 km rule on the line's length
  std::string note;   // where the racing line is not the layout the laps were raced on
};
// Every entry race_laps_of knows, in the order of the racing lines' names.
const std::vector<KnownRaceLaps>& known_race_laps();
// The entry of a track name (as race_laps_of looks it up); nullptr when unknown.
const KnownRaceLaps* race_laps_entry(const std::string& track_name);
// "Grand Prix" or "305 km rule".
std::string race_laps_basis_name(RaceLapsBasis basis);
// The Sporting Regulations' race distance, 305 km; a race is the fewest laps exceeding it.
inline constexpr double kRaceDistanceM = 305000.0;

// The nominal lap: Delta E_f = race fuel x H_lhv / race laps, Delta E_b = 0, m = car + half the
// race fuel, E_b,init = 2 MJ. The race fuel is the rules' allowance, or the tank capacity when
// the rules set none or the tank is smaller.
struct NominalLap {
  int race_laps = 0;
  double race_fuel_kg = 0.0;
  std::string race_fuel_source;  // "race fuel allowance" or "tank capacity"
  double fuel_j = 0.0;
  double battery_delta_j = 0.0;
  double mass_kg = 0.0;
  double battery_init_j = 2e6;
};
NominalLap nominal_lap(const engine::Car& car, const engine::Regulations& rules, int race_laps);

// ---- The request.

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
  std::optional<int> laps;             // race laps for the nominal fuel; default race_laps_of
  std::optional<double> time_limit_s;  // solver wall-clock limit per solve (default 30 s)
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

inline constexpr double kStepMinM = 0.5;
inline constexpr double kStepMaxM = 50.0;
inline constexpr double kFuelMaxMj = 500.0;  // per lap; a full-flow F1 lap burns about 100
// The value of fuel_mj (and --fuel-mj) that asks for the free-fuel lap, and what the table
// shows for its allocation.
inline constexpr const char* kFreeFuel = "free";
inline constexpr const char* kFreeFuelLabel = "free (flow limit only)";
inline constexpr int kLapsMax = 200;
inline constexpr double kTimeLimitMaxS = 3600.0;

// The request resolved into solver inputs (for the nlp method). Throws engine::InputError
// naming the request's fields for bad input.
struct ResolvedLap {
  engine::LapProblem problem;
  std::optional<engine::LapProblem> compare;
  engine::LapOptions options;
  NominalLap nominal;
  nlohmann::json parameters;  // {fuel_mj, battery_mj, mass_kg, battery_init_mj, sources}
  nlohmann::json compare_parameters;
  std::vector<std::string> notes;  // where the parameters came from
};
ResolvedLap resolve_lap(const LapRequest& request);

// Runs the request. Bad input throws engine::InputError naming the request's fields. A solve
// that does not converge is not an exception: the report's document has "converged": false
// with "status" and "reason" (the CLI exits 1); lap_failure() reads that back.
Report run_lap(const LapRequest& request);
// Empty when the report's laps converged; otherwise "<status>: <reason>" of the first failed.
std::string lap_failure(const Report& report);

// A request body: {"track": "bahrain", "car": "f1-2021" | {car document},
// "regulations": name | {regulations document}, "method": "nlp" | "qss", "step_m": 5,
// "fuel_mj": 80 | "free" | null, "battery_mj": 0 | null, "mass_kg": 807 | null,
// "battery_init_mj": 2 | null, "variant": "nominal", "laps": 57 | null,
// "time_limit_s": 30 | null, "compare": {"fuel_mj" (also "free"), "battery_mj", "mass_kg"} | null,
// "trajectory_table": false}; only "track" is required. Unknown fields, wrong types and
// out-of-range values are InputErrors naming "<source>: <field>".
LapRequest lap_request_from_json(const nlohmann::json& body, const std::string& source);

// ---- The lap plot (the paper's Fig. 5): speed, engine, MGU-K, MGU-H and friction-brake
// power, battery energy and (with two or more laps) the accumulated time difference to the
// first lap, against s. Corners and braking zones of the first lap are shaded.
struct PlotLap {
  std::string label;
  const engine::LapSolution* solution = nullptr;
};
// `track` is the sampled track the laps were solved on (for the shading of corners).
svg::Chart lap_plot_chart(const std::string& title, const engine::Track& track,
                          const std::vector<PlotLap>& laps);

// The nodes of a lap shaded as corner or braking zone: friction braking above 1 kW or a radius
// below 300 m, with gaps shorter than 20 m closed.
std::vector<bool> corner_or_braking_mask(const engine::Track& track,
                                         const engine::LapTrajectory& trajectory);

// Lift and coast: the distance outside corners and braking zones (corner_or_braking_mask)
// driven with neither engine power (P_e <= 0: fuel off or nearly, engine drag -P_e0) nor
// friction brakes, possibly with MGU-K harvest; shaded in the lap plot.
double lift_and_coast_m(const engine::Track& track, const engine::LapTrajectory& trajectory);

// The per-node trajectory as JSON (SI units, keys as in the report document).
nlohmann::json trajectory_to_json(const engine::LapTrajectory& trajectory);

}  // namespace pitwall::api
