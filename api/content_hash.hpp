#pragma once
// Content hashes: the identity of everything Pitwall caches (maps, plans, runs) is the SHA-256
// of the canonical JSON of its inputs, so an equal request finds the stored result and a
// changed input never does. Canonical = nlohmann's dump(): object keys sorted, no whitespace,
// numbers printed round-trip exact.
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace pitwall::api {

std::string sha256_hex(std::string_view data);
std::string content_hash(const nlohmann::json& inputs);  // sha256_hex(inputs.dump())

}  // namespace pitwall::api
