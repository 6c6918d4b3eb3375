#pragma once
// Cars and regulation sets from their JSON files (data/cars, data/regulations), validated
// strictly: a missing or unknown field or a value outside its physical range is an
// engine::InputError naming the file, the field and the limit.
#include <string>

#include <nlohmann/json.hpp>

#include "engine/model/car.hpp"
#include "engine/model/regulations.hpp"

namespace pitwall::api {

// `source` names the document in errors (a file path, or e.g. "request body").
engine::Car car_from_json(const nlohmann::json& doc, const std::string& source);
engine::Regulations regulations_from_json(const nlohmann::json& doc, const std::string& source);
nlohmann::json to_json(const engine::Car& car);
nlohmann::json to_json(const engine::Regulations& rules);

// A built-in name ("f1-2021") or a path to a JSON file. `field` names the input in errors.
engine::Car resolve_car(const std::string& name_or_path, const std::string& field);
engine::Regulations resolve_regulations(const std::string& name_or_path, const std::string& field);

}  // namespace pitwall::api
