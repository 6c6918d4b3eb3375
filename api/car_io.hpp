#pragma once
// Cars and regulation sets from their JSON files (data/cars, data/regulations), read strictly:
// a missing or unknown field or a value of the wrong type is an engine::InputError naming
// "<file>: <json/pointer>"; the ranges are the engine's (Car::problems(),
// Regulations::problems()), reported at the member the value was read from, with the limit in
// the member's unit. All problems of a document are reported together. Formats: docs/model.md.
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/json_fields.hpp"
#include "engine/model/car.hpp"
#include "engine/model/error.hpp"
#include "engine/model/regulations.hpp"

namespace pitwall::api {

// `source` names the document in errors (a file path, or e.g. "request body: car").
engine::Car car_from_json(const nlohmann::json& doc, const std::string& source);
engine::Regulations regulations_from_json(const nlohmann::json& doc, const std::string& source);
// The file formats again (to_json then from_json gives back the same values).
nlohmann::json to_json(const engine::Car& car);
// A car file may carry a `provenance` object (where its values came from: `pitwall car fit`
// writes the telemetry, line, conditions and fit it was identified by). engine::Car has no place
// for it, so the loader only checks it is an object, and these keep it: the car document with
// `provenance` (null: none), and the provenance of a car document (null when it has none).
nlohmann::json to_json(const engine::Car& car, const nlohmann::json& provenance);
nlohmann::json car_provenance(const nlohmann::json& car_document);
nlohmann::json to_json(const engine::Regulations& rules);

// The members of a car or regulation document that hold a limited engine field: the member's
// JSON pointer (the elements of an array as "*"), the engine's limit (engine::car_limit_table(),
// regulations_limit_table(), deploy_taper_limit_table()) and the factor from the field's SI unit
// to the member's (3.6 for km/h). The readers read exactly these members into these fields; the
// tests check them, and openapi.yaml's minimum/maximum against them.
struct LimitedMember {
  std::string pointer;  // e.g. "/mgu_k/deploy_taper/*/v_kph"
  engine::FieldLimit limit;
  double scale = 1.0;
};
std::vector<LimitedMember> car_limited_members();
std::vector<LimitedMember> regulations_limited_members();
// All of them listed, with the request bodies': input_limits_json (api/request_limits.hpp).

// The lap-time map grids a regulation document names for its era (member `map_grids`,
// docs/maps.md): the grid of normal laps and the grid of in-laps and out-laps. A rules file
// without them uses the 2014-21 grids, "default" and "pit".
struct MapGridNames {
  std::string nominal = "default";
  std::string pit = "pit";
};
MapGridNames map_grids_of(const nlohmann::json& regulations_document);
// The same from a built-in name or file, read and checked like resolve_regulations.
MapGridNames map_grids_of(const std::string& name_or_path, const std::string& field);

// A built-in name ("f1-2021") or a path to a JSON file (anything with a '/' or ending in
// ".json"). `field` names the input in errors (e.g. "--car").
std::filesystem::path car_file(const std::string& name_or_path, const std::string& field);
std::filesystem::path regulations_file(const std::string& name_or_path, const std::string& field);
engine::Car resolve_car(const std::string& name_or_path, const std::string& field);
engine::Regulations resolve_regulations(const std::string& name_or_path, const std::string& field);

// Checks that a car may race under a regulation set: its mass (car and driver, no fuel) is at
// least the regulation's minimum mass, its engine makes power at the regulation's fuel limit,
// it has no MGU-H where the rules forbid one (2026 C5) and movable wings where the rules have
// active aero (2026 B7.1). The sources name the two documents in the error.
void check_car_against_regulations(const engine::Car& car, const std::string& car_source,
                                   const engine::Regulations& rules,
                                   const std::string& rules_source);

}  // namespace pitwall::api
