#pragma once
// The fitted lap-time map (engine/map, paper §V) as a versioned JSON document, and back.
//
//   {"format": "pitwall-lap-time-map", "format_version": 1,
//    "inputs": ["fuel_j", "battery_delta_j", "mass_kg", "battery_init_j"],
//    "ranges": {...}, "nominal": {"n1": net, "n2": net},
//    "battery": {"lower": correction, "upper": correction},
//    "metrics": {...}, "points": {...}, "fit": {...}, "provenance": {...}}
//
// Numbers are written with the shortest round-trip representation, so a document read back
// evaluates bit-identically. Loading is strict: a missing, unknown or mistyped field, a shape
// mismatch or a non-finite number is an engine::InputError naming the JSON path. "provenance"
// (grid spec, content hashes, software version) is owned by the map build and passed through
// untouched.
#include <string>

#include <nlohmann/json.hpp>

#include "engine/map/lap_time_map.hpp"

namespace pitwall::api {

inline constexpr const char* kMapFormat = "pitwall-lap-time-map";
inline constexpr int kMapFormatVersion = 1;

struct MapDocument {
  engine::LapTimeMap map;
  nlohmann::json provenance = nlohmann::json::object();
};

// `provenance` must be a JSON object (InputError otherwise).
nlohmann::json map_to_json(const engine::LapTimeMap& map,
                           const nlohmann::json& provenance = nlohmann::json::object());

// The map's "fit" block: every option the fit was made with (fit_map hashes it into the
// provenance, since the map id names the data, not the fit).
nlohmann::json fit_options_to_json(const engine::MapFitOptions& options);

// `source` names the document in errors (a file path, or e.g. "request body").
MapDocument map_from_json(const nlohmann::json& doc, const std::string& source);

}  // namespace pitwall::api
