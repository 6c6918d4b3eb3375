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

// `schema` with $ref followed and oneOf resolved: the branch that has property `next` (the
// member looked up below it, "count" of a grid axis's {from, to, count}), else the numeric
// branch if there is one (fuel_mj: a number or "free"), else the last that is not null.
inline const json* resolve_schema(const json& spec, const json* s, const std::string& next,
                                  int depth = 0) {
  for (; s != nullptr && depth < 8; ++depth) {
    if (s->contains("$ref")) {
      s = &spec.at(json::json_pointer(s->at("$ref").get<std::string>().substr(1)));
    } else if (s->contains("oneOf")) {
      const json* with_next = nullptr;
      const json* numeric = nullptr;
      const json* not_null = nullptr;
      for (const auto& branch : s->at("oneOf")) {
        const json* b = resolve_schema(spec, &branch, "", depth + 1);
        if (with_next == nullptr && !next.empty() && next != "*" && b != nullptr &&
            b->contains("properties") && b->at("properties").contains(next))
          with_next = &branch;
        const json type = branch.value("type", json());
        const bool is_numeric =
            type == "number" || type == "integer" ||
            (type.is_array() && (std::find(type.begin(), type.end(), "number") != type.end()));
        if (is_numeric && numeric == nullptr) numeric = &branch;
        if (type != "null") not_null = &branch;
      }
      s = with_next != nullptr ? with_next : (numeric != nullptr ? numeric : not_null);
    } else {
      break;
    }
  }
  return s;
}

// The schema of the member at `pointer` below `schema`, following $ref, oneOf (resolve_schema)
// and an array's items ("*").
inline const json* member_schema(const json& spec, const json* schema, const std::string& pointer) {
  std::vector<std::string> tokens;  // the members' pointers have no escaped characters
  for (std::size_t at = 1; at <= pointer.size();) {
    const std::size_t end = std::min(pointer.find('/', at), pointer.size());
    tokens.push_back(pointer.substr(at, end - at));
    at = end + 1;
  }
  const auto next = [&](std::size_t k) { return k < tokens.size() ? tokens[k] : std::string(); };
  const json* s = resolve_schema(spec, schema, next(0));
  for (std::size_t k = 0; k < tokens.size(); ++k) {
    const std::string& token = tokens[k];
    if (s == nullptr) return nullptr;
    if (token == "*") {
      s = s->contains("items") ? resolve_schema(spec, &s->at("items"), next(k + 1)) : nullptr;
    } else if (s->contains("properties") && s->at("properties").contains(token)) {
      s = resolve_schema(spec, &s->at("properties").at(token), next(k + 1));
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
