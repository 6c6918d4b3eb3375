#pragma once
// Request bodies that only the HTTP service has (the CLI takes these as flags): a map request
// (track, car, rules, grid, variant, step), a map evaluation at points, and the downsampling of
// a lap's trajectories for a response. Strict like every api/ reader: unknown members, wrong
// types and out-of-range values are InputErrors naming "<source>: <path>" and the limit.
#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

#include "api/map_build.hpp"
#include "api/map_use_cases.hpp"

namespace pitwall::api {

inline constexpr std::size_t kMapEvalPointsMax = 10000;

// {"track", "car", "regulations", "grid" (a name; the server replaces an inline grid object by
// the file it stored it in), "variant", "step_m"}; every member optional (MapInputs defaults).
MapInputs map_inputs_from_json(const nlohmann::json& body, const std::string& source);

// {"points": [{"fuel_mj", "battery_mj", "mass_kg", "battery_init_mj"}, ...], "derivatives"}:
// 1..kMapEvalPointsMax points, all four inputs required (energies in MJ).
MapEvalRequest map_eval_request_from_json(const nlohmann::json& body, const std::string& source);

// The body of one MPC step (api/race_use_cases.hpp's mpc_step_request_from_json): a session's
// race definition (a plan request) and one lap's measurement {"lap", "fuel_mj" (fuel energy
// used since the start, the step's fuel_used_mj), "battery_mj", "events"}. Any other member
// is refused (a measurement cannot redefine the race); the definition's pit_laps become known
// pit-stop events unless the measurement gives its own. Every error names the measurement's
// member as the client sent it ("<source>: fuel_mj", never fuel_used_mj).
nlohmann::json mpc_step_body(const nlohmann::json& definition, const nlohmann::json& measurement,
                             const std::string& source);
// `text` (a field, message or limit of a step's error) with the step request's names replaced
// by the measurement's: fuel_used_mj -> fuel_mj. For errors the worker finds after validation.
std::string mpc_measurement_names(std::string text);

// Every array member of `trajectory` (one value per node) cut to at most `samples` evenly
// spaced nodes, the first and the last always kept; samples == 0 keeps all.
nlohmann::json downsample_trajectory(const nlohmann::json& trajectory, std::size_t samples);

}  // namespace pitwall::api
