#pragma once
// The lap-time maps of a race (api/race_setup.hpp's resolve_race): found by a file path, a map
// id or the request's inputs (track, car, rules, grid, step and the lap kind's variant), and
// checked against the request by their provenance hashes (api/map_use_cases.cpp's fit_map
// writes them), so a map of another track, car, rules or variant is an error naming the map
// and the mismatch, never used.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/map_build.hpp"
#include "api/map_use_cases.hpp"
#include "engine/model/car.hpp"
#include "engine/model/error.hpp"
#include "engine/model/regulations.hpp"
#include "engine/race/race_problem.hpp"

namespace pitwall::api {

struct RaceBase;
struct RaceFields;

// "in-lap" etc.: the map variant of a lap kind; "nominal" for normal laps, "safety-car".
const char* map_variant_of(engine::LapKind kind);

// The request's field that names the map of `kind` ("maps/in_lap", "--in-lap-map", ...).
const std::string& map_field_of(const RaceFields& fields, engine::LapKind kind);

// The map of `kind`: the one given loaded, by file or id, else the stored map of the request's
// inputs; `how` receives "loaded", "file", "id" or "inputs". None found is an InputError naming
// the map's field, saying which laps need it (`why`) and how to build it.
StoredMap find_race_map(const RaceBase& base, engine::LapKind kind, const std::string& why,
                        std::string& how);

// The problems of map `m` used for laps of `kind`: no provenance, or one of another track (as
// sampled at the map's step; `track_hashes` keeps the hash per step), car, rules or variant.
void check_provenance(const StoredMap& m, engine::LapKind kind, const RaceBase& base,
                      const engine::Car& car, const engine::Regulations& rules,
                      std::map<double, std::string>& track_hashes,
                      std::vector<engine::FieldProblem>& out);

// The provenance blocks ({"track": {name, hash}, "car": ..., "regulations": ..., "variant",
// "step_m", "map_id"}) that fit_map writes for these inputs and check_provenance checks: for
// tests and tools that make maps by other means (synthetic data).
nlohmann::json race_map_provenance(const MapInputs& inputs);

}  // namespace pitwall::api
