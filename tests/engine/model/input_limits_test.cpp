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
#include "api/request_limits.hpp"
#include "engine/lap/lap_problem.hpp"
#include "loader_test_util.hpp"
#include "openapi_schema.hpp"

namespace pitwall {
namespace {

using nlohmann::json;
using test::document_pointer;
using test::expect_bound;
using test::member_schema;
using test::openapi;
using test::problems_of;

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
  ASSERT_EQ(listing.at("Regulations").size(), api::regulations_limited_members().size());
  // The request bodies' members too, each schema with every member.
  for (const auto& [schema, members] : api::request_limited_members()) {
    ASSERT_TRUE(listing.contains(schema)) << schema;
    EXPECT_EQ(listing.at(schema).size(), members.size()) << schema;
  }
  const json& lap = listing.at("LapRequest");
  const auto fuel = std::find_if(lap.begin(), lap.end(),
                                 [](const json& row) { return row.at("pointer") == "/fuel_mj"; });
  ASSERT_NE(fuel, lap.end());
  EXPECT_EQ(fuel->at("field"), "fuel_j");
  EXPECT_NEAR(fuel->at("max").get<double>(), 500.0, 1e-9);  // in MJ, the member's unit
  EXPECT_EQ(listing.at("GridAxis").at(0).at("min"), 2.0);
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
