#pragma once
// Request bodies that only the HTTP service has (the CLI takes these as flags): a map request
// (track, car, rules, grid, variant, step), a map evaluation at points, and the downsampling of
// a lap's trajectories for a response. Strict like every api/ reader: unknown members, wrong
// types and out-of-range values are InputErrors naming "<source>: <path>" and the limit. (An
// MPC session's lap measurement is read with the race requests: api/race_use_cases.hpp's
// mpc_lap_request_from_json.)
#include <cstddef>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "api/map_adaptive_build.hpp"
#include "api/map_build.hpp"
#include "api/map_use_cases.hpp"

namespace pitwall::api {

inline constexpr std::size_t kMapEvalPointsMax = 10000;

// {"track", "car", "regulations", "grid" (a name; the server replaces an inline grid object by
// the file it stored it in), "variant", "step_m"}; every member optional (MapInputs defaults).
MapInputs map_inputs_from_json(const nlohmann::json& body, const std::string& source);

// A map request of the service: its inputs, and with "adaptive" the adaptive build
// (api/map_adaptive_build.hpp) of the CLI's `map build --adaptive` instead of the grid's.
struct MapRequestBody {
  MapInputs inputs;
  // Its inputs are `inputs`; target_rmse_s, max_solves and validation_grid are the request's
  // (else the CLI's defaults), the rest the AdaptiveBuildRequest defaults (the server sets
  // where it runs).
  std::optional<AdaptiveBuildRequest> adaptive;
};

// map_inputs_from_json's members and "adaptive": null (a grid build) or
// {"target_rmse_s", "max_solves", "validation_grid" (a grid name, or null / "none" for no
// validation)}, each optional, the numbers within engine::adaptive_options_limit_table().
MapRequestBody map_request_from_json(const nlohmann::json& body, const std::string& source);

// {"points": [{"fuel_mj", "battery_mj", "mass_kg", "battery_init_mj"}, ...], "derivatives"}:
// 1..kMapEvalPointsMax points, all four inputs required (energies in MJ).
MapEvalRequest map_eval_request_from_json(const nlohmann::json& body, const std::string& source);

// Every array member of `trajectory` (one value per node) cut to at most `samples` evenly
// spaced nodes, the first and the last always kept; samples == 0 keeps all.
nlohmann::json downsample_trajectory(const nlohmann::json& trajectory, std::size_t samples);

}  // namespace pitwall::api
