// Request parsers on inputs found by the fuzz target (tests/fuzz/fuzz_requests.cpp): bad input
// must be an engine::InputError naming the field, never another exception (which the service
// would answer with a 5xx).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/car_fit_use_case.hpp"
#include "api/car_io.hpp"
#include "api/service_requests.hpp"
#include "engine/model/error.hpp"

namespace {

using nlohmann::json;
using namespace pitwall;

template <class F>
engine::FieldProblem first_problem(F&& f) {
  try {
    f();
  } catch (const engine::InputError& e) {
    return e.problems().front();
  }
  ADD_FAILURE() << "no InputError";
  return {};
}

json car_fit_body(const std::string& car) {
  return {{"track", "bahrain"},
          {"car", car},
          {"laps",
           {{{"telemetry_csv", "Time,Distance,Speed\n0,0,100\n"},
             {"mass_kg", 760},
             {"battery_mj", -2},
             {"battery_init_mj", 4}}}}};
}

std::vector<engine::FieldProblem> map_request_problems(const json& body) {
  try {
    api::map_request_from_json(body, "request body");
  } catch (const engine::InputError& e) {
    return e.problems();
  }
  return {};
}

}  // namespace

TEST(RequestParsers, AMapRequestWithAdaptiveAsksForTheAdaptiveBuild) {
  const auto r =
      api::map_request_from_json(json::parse(R"({"track": "bahrain", "step_m": 10, "adaptive":
                      {"target_rmse_s": 0.05, "max_solves": 100, "validation_grid": null}})"),
                                 "request body");
  ASSERT_TRUE(r.adaptive);
  EXPECT_EQ(r.inputs.track, "bahrain");
  EXPECT_EQ(r.adaptive->inputs.step_m, 10.0);
  EXPECT_EQ(r.adaptive->target_rmse_s, 0.05);
  EXPECT_EQ(r.adaptive->max_solves, 100);
  EXPECT_EQ(r.adaptive->validation_grid, "");  // null: no validation
  const auto named = api::map_request_from_json(
      json::parse(R"({"adaptive": {"validation_grid": "paper"}})"), "request body");
  EXPECT_EQ(named.adaptive->validation_grid, "paper");
  EXPECT_EQ(api::map_request_from_json(json::parse(R"({"adaptive": {"validation_grid": "none"}})"),
                                       "request body")
                .adaptive->validation_grid,
            "");
}

TEST(RequestParsers, AnEmptyAdaptiveObjectHasTheCliDefaultsAndNoneIsAGridBuild) {
  const auto r = api::map_request_from_json(json::parse(R"({"adaptive": {}})"), "request body");
  ASSERT_TRUE(r.adaptive);
  const api::AdaptiveBuildRequest cli;  // what `map build --adaptive` runs without its flags
  EXPECT_EQ(r.adaptive->target_rmse_s, cli.target_rmse_s);
  EXPECT_EQ(r.adaptive->max_solves, cli.max_solves);
  EXPECT_EQ(r.adaptive->validation_grid, api::kDefaultValidationGrid);
  EXPECT_FALSE(
      api::map_request_from_json(json::parse(R"({"track": "bahrain"})"), "request body").adaptive);
  EXPECT_FALSE(
      api::map_request_from_json(json::parse(R"({"adaptive": null})"), "request body").adaptive);
}

TEST(RequestParsers, EachBadAdaptiveMemberIsNamedWithItsLimit) {
  const auto one = [](const char* adaptive) {
    const auto p =
        map_request_problems(json::parse(std::string(R"({"adaptive": )") + adaptive + "}"));
    EXPECT_EQ(p.size(), 1u) << adaptive;
    return p.empty() ? engine::FieldProblem{} : p.front();
  };
  auto p = one(R"({"target_rmse_s": 0})");
  EXPECT_EQ(p.field, "request body: adaptive/target_rmse_s");
  EXPECT_EQ(p.limit, "0 < target_rmse_s <= 10");
  p = one(R"({"target_rmse_s": "small"})");
  EXPECT_EQ(p.field, "request body: adaptive/target_rmse_s");
  p = one(R"({"max_solves": 0})");
  EXPECT_EQ(p.field, "request body: adaptive/max_solves");
  EXPECT_EQ(p.limit, "1 <= max_solves <= 100000");
  p = one(R"({"max_solves": 100001})");
  EXPECT_EQ(p.limit, "1 <= max_solves <= 100000");
  p = one(R"({"max_solves": 2.5})");
  EXPECT_EQ(p.field, "request body: adaptive/max_solves");
  EXPECT_NE(p.message.find("whole number"), std::string::npos) << p.message;
  p = one(R"({"validation_grid": 3})");
  EXPECT_EQ(p.field, "request body: adaptive/validation_grid");
  p = one(R"({"validation_grid": ""})");
  EXPECT_EQ(p.field, "request body: adaptive/validation_grid");
  p = one(R"({"budget": 10})");
  EXPECT_EQ(p.field, "request body: adaptive/budget");
  EXPECT_NE(p.message.find("not a known field"), std::string::npos) << p.message;
  EXPECT_NE(p.limit.find("max_solves"), std::string::npos) << p.limit;
  p = one(R"(true)");
  EXPECT_EQ(p.field, "request body: adaptive");
  // Every bad member at once, and the inputs' too.
  const auto all = map_request_problems(
      json::parse(R"({"step_m": 0, "adaptive": {"target_rmse_s": 11, "max_solves": -1, "x": 1}})"));
  EXPECT_EQ(all.size(), 4u);
}

TEST(RequestParsers, AMapRequestWithAnUnknownMemberIsRefused) {
  const auto p = map_request_problems(json::parse(R"({"track": "bahrain", "adaptiv": {}})"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p.front().field, "request body: adaptiv");
  EXPECT_NE(p.front().limit.find("adaptive"), std::string::npos) << p.front().limit;
}

TEST(RequestParsers, ACarFilePathLongerThanTheFileSystemAllowsIsNoSuchFile) {
  // A backslash makes a path; 300 bytes is more than a file name may have (NAME_MAX), which
  // made std::filesystem throw instead of the loader answering.
  const std::string path = std::string(300, 'a') + "\\car.json";
  for (const auto& p : {first_problem([&] { api::resolve_car(path, "--car"); }),
                        first_problem([&] { api::resolve_regulations(path, "--regulations"); })}) {
    EXPECT_NE(p.message.find("no such file"), std::string::npos) << p.message;
  }
  EXPECT_EQ(first_problem([&] { api::resolve_car(path, "--car"); }).field, "--car");
}

TEST(RequestParsers, ACarFitRequestRefusesABackslashInANameAsAPath) {
  for (const std::string& car : {std::string("a\\b"), std::string(300, 'a') + "\\b"}) {
    const auto p = first_problem([&] {
      const auto request = api::car_fit_request_from_json(car_fit_body(car), "request body", false);
      api::check_car_fit_request(request, true);
    });
    EXPECT_EQ(p.field, "request body: car");
    EXPECT_NE(p.message.find("is a file path"), std::string::npos) << p.message;
  }
}
