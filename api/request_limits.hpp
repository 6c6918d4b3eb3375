#pragma once
// The members of the request bodies that hold a limited engine field, by the openapi.yaml schema
// they belong to: the member's JSON pointer ("*": the elements of an array), the engine's limit
// and the factor from the field's SI unit to the member's. The request readers read exactly
// these members into these fields; the tests check openapi.yaml's bounds against them.
#include <map>
#include <string>
#include <vector>

#include "api/car_io.hpp"

namespace pitwall::api {

// {"LapRequest": [...], "RaceBase": [...], "SweepRequest": [...], ...}.
std::map<std::string, std::vector<LimitedMember>> request_limited_members();

}  // namespace pitwall::api
