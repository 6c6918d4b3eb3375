#pragma once
// The members of the request bodies that hold a limited engine field, by the openapi.yaml schema
// they belong to: the member's JSON pointer ("*": the elements of an array), the engine's limit
// and the factor from the field's SI unit to the member's. The request readers read exactly
// these members into these fields; the tests check openapi.yaml's bounds against them.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/car_io.hpp"
#include "engine/model/limits.hpp"

namespace pitwall::api {

// {"LapRequest": [...], "RaceBase": [...], "SweepRequest": [...], "GridAxis": [...], ...}.
std::map<std::string, std::vector<LimitedMember>> request_limited_members();

// Every limited member of the documents (car_limited_members, regulations_limited_members) and
// of the request bodies (request_limited_members), by schema: {"Car": [...], "Regulations":
// [...], "LapRequest": [...], ...}, each member's pointer, engine field, unit, bounds in the
// member's unit, inclusiveness, whether null (unlimited) is allowed and why.
nlohmann::json input_limits_json();

// Names the fields of an engine table's check as one request member: its field in errors (a
// flag such as "--step-m", or a body's path), its name in the limit text and the factor from
// the field's SI unit to the member's (1e-6 for MJ).
engine::FieldNamer member_namer(const std::string& field, const std::string& name,
                                double scale = 1.0);

}  // namespace pitwall::api
