#pragma once
// The lap solver's types as JSON, for what crosses a process boundary: a solve handed to a
// worker process (api/worker_protocol.hpp) carries the sampled track, the car and the rules
// inline, so the worker solves exactly what the coordinator hashed, and sends back the
// solution's summary. Units are in the keys, SI throughout.
#include <string>

#include <nlohmann/json.hpp>

#include "engine/lap/lap_problem.hpp"
#include "engine/lap/lap_solution.hpp"
#include "engine/model/track.hpp"

namespace pitwall::api {

nlohmann::json to_json(const engine::Track& track);  // sampled: curvature and slope per sample
engine::Track sampled_track_from_json(const nlohmann::json& doc, const std::string& source);

const char* variant_name(const engine::LapVariant& variant);  // "nominal", "in-lap", ...
nlohmann::json to_json(const engine::LapOptions& options);
engine::LapOptions lap_options_from_json(const nlohmann::json& doc, const std::string& source);

// The problem without its per-solve parameters (fuel, battery, mass), which vary along a map
// grid: track, car, rules, variant and model switches.
nlohmann::json lap_setup_to_json(const engine::LapProblem& problem);
engine::LapProblem lap_setup_from_json(const nlohmann::json& doc, const std::string& source);

// Status, reason, lap time, energies, sensitivities and diagnostics; no trajectories.
nlohmann::json lap_summary_to_json(const engine::LapSolution& solution);

}  // namespace pitwall::api
