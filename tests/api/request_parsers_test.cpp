// Request parsers on inputs found by the fuzz target (tests/fuzz/fuzz_requests.cpp): bad input
// must be an engine::InputError naming the field, never another exception (which the service
// would answer with a 5xx).
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "api/car_fit_use_case.hpp"
#include "api/car_io.hpp"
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

}  // namespace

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
