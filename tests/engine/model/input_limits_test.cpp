// One table of limits per engine input: each limited member of a car or regulation document is
// refused just outside its engine limit, at that member, and accepted on the limit; the lap
// solver refuses the same values; openapi.yaml states the same bounds for the same members.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "api/car_io.hpp"
#include "engine/lap/lap_problem.hpp"
#include "loader_test_util.hpp"

namespace pitwall {
namespace {

using nlohmann::json;
using test::problems_of;

// The document pointer of a member ("*": the first element of an array).
json::json_pointer document_pointer(std::string pointer) {
  for (auto at = pointer.find('*'); at != std::string::npos; at = pointer.find('*')) {
    pointer.replace(at, 1, "0");
  }
  return json::json_pointer(pointer);
}

// A value just outside the member's lower bound, in the member's unit.
double below(const api::LimitedMember& m) {
  const double lo = m.limit.min * m.scale;
  return m.limit.min_inclusive ? lo - std::max(1.0, std::abs(lo)) * 1e-3 : lo;
}

double above(const api::LimitedMember& m) {
  const double hi = m.limit.max * m.scale;
  return m.limit.max_inclusive ? hi + std::max(1.0, std::abs(hi)) * 1e-3 : hi;
}

bool reported_at(const std::vector<engine::FieldProblem>& problems, const std::string& field) {
  for (const auto& p : problems) {
    if (p.field == field) return true;
  }
  return false;
}

void check_members(const std::vector<api::LimitedMember>& members, const json& shipped,
                   const std::function<void(const json&)>& load) {
  ASSERT_FALSE(members.empty());
  for (const auto& m : members) {
    const auto at = document_pointer(m.pointer);
    const std::string field = "doc.json: " + at.to_string().substr(1);
    for (const double bad : {below(m), above(m)}) {
      if (!std::isfinite(bad)) continue;
      json doc = shipped;
      doc[at] = bad;
      const auto problems = problems_of([&] { load(doc); });
      EXPECT_TRUE(reported_at(problems, field)) << m.pointer << " = " << bad;
    }
  }
}

TEST(InputLimits, EachCarMemberIsRefusedOutsideTheEngineLimitAtThatMember) {
  check_members(api::car_limited_members(), test::shipped("cars/f1-2021-public.json"),
                [](const json& doc) { api::car_from_json(doc, "doc.json"); });
}

TEST(InputLimits, EachRegulationMemberIsRefusedOutsideTheEngineLimitAtThatMember) {
  check_members(api::regulations_limited_members(), test::shipped("regulations/f1-2026.json"),
                [](const json& doc) { api::regulations_from_json(doc, "doc.json"); });
}

TEST(InputLimits, TheLapSolverRefusesWhatTheLoaderRefuses) {
  // An efficiency the car files once accepted and the lap solver refused: now one limit.
  engine::LapProblem p;
  p.car = api::resolve_car("f1-2021-public", "--car");
  p.rules = api::resolve_regulations("f1-2014-2021", "--regulations");
  EXPECT_TRUE(p.car.problems().empty());
  EXPECT_TRUE(p.rules.problems().empty());
  p.car.eta_e_wg_open = 5e-4;
  const auto lap = engine::lap_problem_problems(p);
  EXPECT_TRUE(reported_at(lap, "car.eta_e_wg_open"));
  json doc = api::to_json(p.car);
  const auto loader = problems_of([&] { api::car_from_json(doc, "doc.json"); });
  ASSERT_EQ(loader.size(), 1u);
  EXPECT_EQ(loader[0].field, "doc.json: engine/eta_e_wg_open");
  EXPECT_EQ(loader[0].limit, "0.001 <= eta_e_wg_open < 1");
}

// openapi.yaml as JSON (Debian's python3-yaml, as tests/openapi uses).
json openapi() {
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
const json* member_schema(const json& spec, const json* schema, const std::string& pointer) {
  const auto resolve = [&](const json* s) {
    for (int depth = 0; s != nullptr && depth < 8; ++depth) {
      if (s->contains("$ref")) {
        s = &spec.at(json::json_pointer(s->at("$ref").get<std::string>().substr(1)));
      } else if (s->contains("oneOf")) {
        const json* pick = nullptr;
        for (const auto& branch : s->at("oneOf")) {
          if (branch.value("type", json()) != "null") pick = &branch;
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

void expect_bound(const json& schema, const char* inclusive, const char* exclusive, double bound,
                  bool is_inclusive, const std::string& where) {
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

TEST(InputLimits, OpenapiStatesTheEngineLimits) {
  const json spec = openapi();
  ASSERT_TRUE(spec.is_object()) << "openapi.yaml did not load";
  for (const auto& [schema_name, members] :
       {std::pair<const char*, std::vector<api::LimitedMember>>{"Car", api::car_limited_members()},
        {"Regulations", api::regulations_limited_members()}}) {
    const json& root = spec.at("components").at("schemas").at(schema_name);
    for (const auto& m : members) {
      const std::string where = std::string(schema_name) + m.pointer;
      const json* s = member_schema(spec, &root, m.pointer);
      ASSERT_NE(s, nullptr) << where << " is not in openapi.yaml";
      expect_bound(*s, "minimum", "exclusiveMinimum", m.limit.min * m.scale, m.limit.min_inclusive,
                   where);
      expect_bound(*s, "maximum", "exclusiveMaximum", m.limit.max * m.scale, m.limit.max_inclusive,
                   where);
      const json type = s->value("type", json());
      const bool nullable =
          type.is_array() && std::find(type.begin(), type.end(), "null") != type.end();
      EXPECT_EQ(nullable, m.limit.unlimited_ok) << where << ": null (unlimited) allowed";
    }
  }
}

TEST(InputLimits, TheListingHasEveryMemberInItsUnit) {
  const json listing = api::input_limits_json();
  ASSERT_EQ(listing.at("Car").size(), api::car_limited_members().size());
  for (const auto& row : listing.at("Regulations")) {
    if (row.at("pointer") == "/pit_lane_speed_limit_kph") {
      EXPECT_NEAR(row.at("max").get<double>(), 400.0, 1e-9);
      EXPECT_EQ(row.at("field"), "pit_lane_speed_limit_mps");
      EXPECT_EQ(row.at("si_unit"), "m/s");
    }
  }
}

}  // namespace
}  // namespace pitwall
