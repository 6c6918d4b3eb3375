#pragma once
// openapi.yaml read as JSON and the schema of a member below a schema, for the tests that check
// its bounds against the engine's tables.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace pitwall::test {

using nlohmann::json;

// openapi.yaml as JSON (Debian's python3-yaml, as tests/openapi uses).
inline json openapi() {
  const std::string command =
      "/usr/bin/python3 -c 'import json, sys, yaml; "
      "json.dump(yaml.safe_load(open(sys.argv[1])), sys.stdout)' " +
      std::string(PITWALL_SOURCE_DIR) + "/openapi.yaml";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) return nullptr;
  std::string text;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe.get())) > 0;) text.append(buf, n);
  return json::parse(text, nullptr, false);
}

// The schema of the member at `pointer` below `schema`, following $ref, the non-null branch of
// oneOf and an array's items ("*").
inline const json* member_schema(const json& spec, const json* schema, const std::string& pointer) {
  const auto resolve = [&](const json* s) {
    for (int depth = 0; s != nullptr && depth < 8; ++depth) {
      if (s->contains("$ref")) {
        s = &spec.at(json::json_pointer(s->at("$ref").get<std::string>().substr(1)));
      } else if (s->contains("oneOf")) {
        // The numeric branch if there is one (fuel_mj: a number or "free"), else the last
        // that is not null.
        const json* pick = nullptr;
        for (const auto& branch : s->at("oneOf")) {
          const json type = branch.value("type", json());
          const bool numeric =
              type == "number" || type == "integer" ||
              (type.is_array() && (std::find(type.begin(), type.end(), "number") != type.end()));
          if (numeric) {
            pick = &branch;
            break;
          }
          if (type != "null") pick = &branch;
        }
        s = pick;
      } else {
        break;
      }
    }
    return s;
  };
  const json* s = resolve(schema);
  std::vector<std::string> tokens;  // the members' pointers have no escaped characters
  for (std::size_t at = 1; at <= pointer.size();) {
    const std::size_t end = std::min(pointer.find('/', at), pointer.size());
    tokens.push_back(pointer.substr(at, end - at));
    at = end + 1;
  }
  for (const auto& token : tokens) {
    if (s == nullptr) return nullptr;
    if (token == "*") {
      s = s->contains("items") ? resolve(&s->at("items")) : nullptr;
    } else if (s->contains("properties") && s->at("properties").contains(token)) {
      s = resolve(&s->at("properties").at(token));
    } else {
      return nullptr;
    }
  }
  return s;
}

inline void expect_bound(const json& schema, const char* inclusive, const char* exclusive,
                         double bound, bool is_inclusive, const std::string& where) {
  if (!std::isfinite(bound)) {
    EXPECT_FALSE(schema.contains(inclusive) || schema.contains(exclusive)) << where;
    return;
  }
  const char* key = is_inclusive ? inclusive : exclusive;
  const char* other = is_inclusive ? exclusive : inclusive;
  ASSERT_TRUE(schema.contains(key))
      << where << ": openapi.yaml has no " << key << ", the engine " << bound;
  EXPECT_FALSE(schema.contains(other)) << where;
  EXPECT_NEAR(schema.at(key).get<double>(), bound, 1e-9 * std::max(1.0, std::abs(bound)))
      << where << " " << key;
}

// The document pointer of a member ("*": the first element of an array).
inline nlohmann::json::json_pointer document_pointer(std::string pointer) {
  for (auto at = pointer.find('*'); at != std::string::npos; at = pointer.find('*')) {
    pointer.replace(at, 1, "0");
  }
  return nlohmann::json::json_pointer(pointer);
}

}  // namespace pitwall::test
