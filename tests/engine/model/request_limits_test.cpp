// The request bodies' limits are the engine's tables too: each limited member of a lap, map,
// grid, race, sweep, MPC or car-fit request is refused just outside its engine limit at that
// member and accepted on it, and openapi.yaml states the same bounds for the same members.
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "api/car_fit_use_case.hpp"
#include "api/lap_use_case.hpp"
#include "api/map_grid.hpp"
#include "api/race_use_cases.hpp"
#include "api/request_limits.hpp"
#include "api/service_requests.hpp"
#include "engine/lap/lap_limits.hpp"
#include "loader_test_util.hpp"
#include "openapi_schema.hpp"

namespace pitwall {
namespace {

using nlohmann::json;
using test::document_pointer;
using test::problems_of;

// Values just outside a bound, and the bound itself when it is inclusive; in the member's unit.
std::vector<double> outside(const api::LimitedMember& m) {
  const double lo = m.limit.min * m.scale;
  const double hi = m.limit.max * m.scale;
  const bool whole = m.limit.unit == std::string("1");  // laps, counts: whole numbers
  const auto step = [&](double x) { return whole ? 1.0 : std::max(1.0, std::abs(x)) * 1e-3; };
  std::vector<double> out;
  if (std::isfinite(lo)) out.push_back(m.limit.min_inclusive ? lo - step(lo) : lo);
  if (std::isfinite(hi)) out.push_back(m.limit.max_inclusive ? hi + step(hi) : hi);
  return out;
}

std::vector<double> on_limit(const api::LimitedMember& m) {
  std::vector<double> out;
  if (std::isfinite(m.limit.min) && m.limit.min_inclusive) out.push_back(m.limit.min * m.scale);
  if (std::isfinite(m.limit.max) && m.limit.max_inclusive) out.push_back(m.limit.max * m.scale);
  return out;
}

// A whole number as a JSON integer (pit_laps takes no other), anything else as a number.
json value_of(const api::LimitedMember& m, double v) {
  if (m.limit.unit == std::string("1")) return static_cast<long long>(v);
  return v;
}

bool reported_at(const std::vector<engine::FieldProblem>& problems, const std::string& field) {
  return std::any_of(problems.begin(), problems.end(),
                     [&](const engine::FieldProblem& p) { return p.field == field; });
}

// Each member of `schema` set just outside its limit in `valid` is reported at its pointer
// (below `at`, the pointer of the schema's object in `valid`), and on its limit it is not.
void check_members(const std::string& schema, const json& valid, const std::string& at,
                   const std::function<void(const json&)>& read) {
  const auto members = api::request_limited_members().at(schema);
  ASSERT_FALSE(members.empty());
  ASSERT_TRUE(problems_of([&] { read(valid); }).empty()) << schema;
  for (const auto& m : members) {
    const auto pointer = document_pointer(at + m.pointer);
    const std::string field = "body: " + pointer.to_string().substr(1);
    for (const double bad : outside(m)) {
      json doc = valid;
      doc[pointer] = value_of(m, bad);
      EXPECT_TRUE(reported_at(problems_of([&] { read(doc); }), field))
          << schema << m.pointer << " = " << bad;
    }
    for (const double good : on_limit(m)) {
      json doc = valid;
      doc[pointer] = value_of(m, good);
      EXPECT_FALSE(reported_at(problems_of([&] { read(doc); }), field))
          << schema << m.pointer << " = " << good;
    }
  }
}

TEST(RequestLimits, EachLapRequestMemberIsRefusedOutsideTheEngineLimit) {
  check_members("LapRequest", json::parse(R"({"track": "bahrain", "compare": {}})"), "",
                [](const json& doc) { api::lap_request_from_json(doc, "body"); });
}

TEST(RequestLimits, EachRaceRequestMemberIsRefusedOutsideTheEngineLimit) {
  check_members("RaceBase", json::object(), "",
                [](const json& doc) { api::plan_request_from_json(doc, "body"); });
  check_members("PitLaps", json::parse(R"({"pit_laps": [10]})"), "/pit_laps",
                [](const json& doc) { api::plan_request_from_json(doc, "body"); });
  check_members("SweepRequest", json::object(), "",
                [](const json& doc) { api::sweep_request_from_json(doc, "body"); });
  check_members("RaceEvents", json::parse(R"({"pit_stops": [{"in_lap": 10}],
      "safety_cars": [{"first_lap": 20, "last_lap": 22}],
      "overtakes": [{"first_lap": 40, "last_lap": 41}],
      "forced": [{"lap": 30, "fuel_mj": 90, "battery_mj": -1}]})"),
                "", [](const json& doc) { api::race_events_from_json(doc, "body"); });
}

TEST(RequestLimits, EachMapRequestMemberIsRefusedOutsideTheEngineLimit) {
  check_members("MapRequest", json::parse(R"({"adaptive": {}})"), "",
                [](const json& doc) { api::map_request_from_json(doc, "body"); });
  check_members(
      "MapEvalRequest",
      json::parse(
          R"({"points": [{"fuel_mj": 90, "battery_mj": 0, "mass_kg": 800, "battery_init_mj": 2}]})"),
      "", [](const json& doc) { api::map_eval_request_from_json(doc, "body"); });
}

TEST(RequestLimits, EachCarFitRequestMemberIsRefusedOutsideTheEngineLimit) {
  check_members("CarFitRequest", json::parse(R"({"track": "bahrain", "laps": [{"telemetry_csv":
      "x", "mass_kg": 800, "battery_mj": -1, "battery_init_mj": 2}]})"),
                "", [](const json& doc) { api::car_fit_request_from_json(doc, "body", false); });
}

TEST(RequestLimits, EachGridAxisMemberIsRefusedOutsideTheEngineLimit) {
  check_members("GridAxis", json::parse(R"({"name": "g",
      "nominal": {"fuel_mj": [{"from": 70, "to": 90, "count": 3}], "battery_delta_mj": [0],
                  "mass_kg": [800]},
      "battery": {"fuel_mj": [80], "battery_delta_mj": [0], "mass_kg": [800],
                  "battery_init_mj": [2]}})"),
                "/nominal/fuel_mj", [](const json& doc) { api::grid_from_json(doc, "body"); });
}

TEST(RequestLimits, OpenapiBoundsALapsTimeLimitWithinTheSolveBudget) {
  // The server bounds a lap's time_limit_s by its configured maximum (below the engine's, so
  // not a member above): openapi.yaml states the engine's lower bound and a maximum within it.
  const json spec = test::openapi();
  ASSERT_TRUE(spec.is_object()) << "openapi.yaml did not load";
  const json& root = spec.at("components").at("schemas").at("LapRequest");
  const json* s = test::member_schema(spec, &root, "/time_limit_s");
  ASSERT_NE(s, nullptr);
  const auto& budget = engine::limit_named(engine::solve_budget_limit_table(), "time_limit_s");
  test::expect_bound(*s, "minimum", "exclusiveMinimum", budget.min, budget.min_inclusive,
                     "LapRequest/time_limit_s");
  ASSERT_TRUE(s->contains("maximum"));
  EXPECT_LE(s->at("maximum").get<double>(), budget.max);
}

TEST(RequestLimits, OpenapiStatesTheEngineLimitsOfTheRequestBodies) {
  const json spec = test::openapi();
  ASSERT_TRUE(spec.is_object()) << "openapi.yaml did not load";
  for (const auto& [schema_name, members] : api::request_limited_members()) {
    ASSERT_TRUE(spec.at("components").at("schemas").contains(schema_name)) << schema_name;
    const json& root = spec.at("components").at("schemas").at(schema_name);
    for (const auto& m : members) {
      const std::string where = schema_name + m.pointer;
      const json* s = test::member_schema(spec, &root, m.pointer);
      ASSERT_NE(s, nullptr) << where << " is not in openapi.yaml";
      test::expect_bound(*s, "minimum", "exclusiveMinimum", m.limit.min * m.scale,
                         m.limit.min_inclusive, where);
      test::expect_bound(*s, "maximum", "exclusiveMaximum", m.limit.max * m.scale,
                         m.limit.max_inclusive, where);
    }
  }
}

}  // namespace
}  // namespace pitwall
