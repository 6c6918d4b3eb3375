// The car loader: shipped files load with the documented values, and each kind of bad input
// (missing, unknown, wrong type, non-finite, out of range, inconsistent, bad JSON) is an
// InputError naming the file, the JSON path and the limit.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>

#include "api/car_io.hpp"
#include "loader_test_util.hpp"

namespace pitwall {
namespace {

using nlohmann::json;
using test::problem_for;
using test::problems_of;

std::vector<engine::FieldProblem> car_problems(const json& doc) {
  return problems_of([&] { api::car_from_json(doc, "car.json"); });
}

json public_car() {
  return test::shipped("cars/f1-2021-public.json");
}

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("pitwall-h2-" + name);
  std::ofstream(path) << text;
  return path;
}

TEST(CarLoader, ShippedPublicCarHasTheReferenceFigures) {
  const engine::Car car = api::resolve_car("f1-2021-public", "--car");
  EXPECT_EQ(car.name, "f1-2021-public");
  EXPECT_DOUBLE_EQ(car.mass_car_kg, 752.0);
  EXPECT_DOUBLE_EQ(car.mass_nominal_kg, 800.0);
  EXPECT_DOUBLE_EQ(car.cd0_kg_per_m, 0.92);
  EXPECT_DOUBLE_EQ(car.cd1_kg, 40.0);
  EXPECT_DOUBLE_EQ(car.c_roll, 0.015);
  EXPECT_DOUBLE_EQ(car.c_s, 0.95);
  EXPECT_DOUBLE_EQ(car.h_lhv_j_per_kg, 43.44e6);
  EXPECT_DOUBLE_EQ(car.eta_e_wg_closed, 0.489);
  EXPECT_DOUBLE_EQ(car.eta_e_wg_open, 0.5097);
  EXPECT_DOUBLE_EQ(car.p_e0_w, 40e3);
  EXPECT_TRUE(car.has_mgu_h);
  EXPECT_DOUBLE_EQ(car.eta_h_wg_closed, -0.0497);
  EXPECT_DOUBLE_EQ(car.eta_h_wg_open, 0.0);
  EXPECT_DOUBLE_EQ(car.alpha_k_per_w, 4.2e-7);
  EXPECT_DOUBLE_EQ(car.alpha_h_per_w, 8e-7);
  EXPECT_DOUBLE_EQ(car.alpha_b_per_w, 2.5e-7);
  EXPECT_DOUBLE_EQ(car.p_aux_w, 1500.0);
  EXPECT_DOUBLE_EQ(car.mgu_k_power_max_w, 120e3);
  EXPECT_DOUBLE_EQ(car.lateral.quadratic_n_s2_per_m2, 2.68);
  EXPECT_DOUBLE_EQ(car.lateral.linear_n_s_per_m, 50.4);
  EXPECT_DOUBLE_EQ(car.lateral.constant_n, 14126.0);
  EXPECT_DOUBLE_EQ(car.traction.quadratic_n_s2_per_m2, 1.8);
  EXPECT_DOUBLE_EQ(car.traction.constant_n, 9300.0);
  EXPECT_DOUBLE_EQ(car.braking.quadratic_n_s2_per_m2, 2.32);
  EXPECT_DOUBLE_EQ(car.braking.constant_n, 14126.0);
  // Paper definitions of (51), (55), chosen with k_tot k_fric < 1 (docs/model.md).
  EXPECT_DOUBLE_EQ(car.k_bb_tot, 0.75);
  EXPECT_DOUBLE_EQ(car.k_bb_fric, 1.0);
}

TEST(CarLoader, DefaultCarLoadsAndRoundTrips) {
  for (const char* name : {"f1-2021", "f1-2021-public"}) {
    const engine::Car car = api::resolve_car(name, "--car");
    EXPECT_EQ(car.name, name);
    const json again = api::to_json(car);
    const engine::Car back = api::car_from_json(again, "round trip");
    EXPECT_EQ(api::to_json(back), again) << name;
  }
}

TEST(CarLoader, CarWithoutMguHUsesNull) {
  json doc = public_car();
  doc["mgu_h"] = nullptr;
  const engine::Car car = api::car_from_json(doc, "car.json");
  EXPECT_FALSE(car.has_mgu_h);
  EXPECT_EQ(api::to_json(car)["mgu_h"], nullptr);
}

TEST(CarLoader, MissingFieldsAreNamedWithTheirLimit) {
  json doc = public_car();
  doc.erase("cd0_kg_per_m");
  doc["envelope"]["lateral"].erase("c3_n");
  doc.erase("brake_balance");
  doc.erase("mgu_h");
  const auto problems = car_problems(doc);
  auto p = problem_for(problems, "car.json: cd0_kg_per_m");
  EXPECT_EQ(p.message, "is missing");
  EXPECT_EQ(p.limit, "0 < cd0_kg_per_m <= 10");
  p = problem_for(problems, "car.json: envelope/lateral/c3_n");
  EXPECT_EQ(p.message, "is missing");
  EXPECT_EQ(p.limit, "0 < c3_n <= 1e+06");
  p = problem_for(problems, "car.json: brake_balance");
  EXPECT_EQ(p.limit, "a JSON object");
  p = problem_for(problems, "car.json: mgu_h");
  EXPECT_NE(p.limit.find("null for a car without an MGU-H"), std::string::npos);
  EXPECT_EQ(problems.size(), 4u);  // all reported together, nothing else
}

TEST(CarLoader, UnknownFieldsAreRejected) {
  json doc = public_car();
  doc["cd2_kg"] = 1.0;
  doc["envelope"]["lateral"]["c4_n"] = 1.0;
  const auto problems = car_problems(doc);
  auto p = problem_for(problems, "car.json: cd2_kg");
  EXPECT_EQ(p.message, "is not a known field");
  EXPECT_NE(p.limit.find("cd0_kg_per_m"), std::string::npos);
  p = problem_for(problems, "car.json: envelope/lateral/c4_n");
  EXPECT_NE(p.limit.find("c1_n_s2_per_m2"), std::string::npos);
  EXPECT_EQ(problems.size(), 2u);
}

TEST(CarLoader, WrongTypesAreRejected) {
  json doc = public_car();
  doc["c_s"] = "0.95";
  doc["name"] = 3;
  doc["mgu_h"] = 5;
  doc["engine"]["p_e0_w"] = true;
  doc["mgu_k"] = json::array();
  const auto problems = car_problems(doc);
  EXPECT_EQ(problem_for(problems, "car.json: c_s").message, "must be a number, not string");
  EXPECT_EQ(problem_for(problems, "car.json: name").message, "must be a non-empty string");
  EXPECT_EQ(problem_for(problems, "car.json: mgu_h").message,
            "must be a JSON object or null, not number");
  EXPECT_EQ(problem_for(problems, "car.json: engine/p_e0_w").message,
            "must be a number, not boolean");
  EXPECT_EQ(problem_for(problems, "car.json: mgu_k").message, "must be a JSON object, not array");
  EXPECT_EQ(problems.size(), 5u);
}

TEST(CarLoader, NonFiniteValuesAreRejected) {
  json doc = public_car();
  doc["c_roll"] = std::numeric_limits<double>::quiet_NaN();  // possible in an inline request
  doc["envelope"]["braking"]["d1_n_s2_per_m2"] = std::numeric_limits<double>::infinity();
  const auto problems = car_problems(doc);
  EXPECT_EQ(problem_for(problems, "car.json: c_roll").message, "is not a finite number");
  EXPECT_EQ(problem_for(problems, "car.json: envelope/braking/d1_n_s2_per_m2").message,
            "is not a finite number");
  // In a file, a number beyond double range is reported against the file.
  std::string text = public_car().dump(2);
  text.replace(text.find("0.92"), 4, "1e999");
  const auto path = write_temp("overflow.json", text);
  const auto file_problems = problems_of([&] { api::resolve_car(path.string(), "--car"); });
  ASSERT_EQ(file_problems.size(), 1u);
  EXPECT_EQ(file_problems[0].field, path.string());
  EXPECT_NE(file_problems[0].message.find("1e999"), std::string::npos);
}

struct RangeCase {
  std::string pointer;  // JSON pointer into the car
  double value;
  std::string field;  // as reported, after "car.json: "
  std::string limit;
};

class CarRangeTest : public ::testing::TestWithParam<RangeCase> {};

TEST_P(CarRangeTest, OutOfRangeValueIsNamedWithItsLimit) {
  const RangeCase& c = GetParam();
  json doc = public_car();
  doc[json::json_pointer(c.pointer)] = c.value;
  const auto problems = car_problems(doc);
  ASSERT_EQ(problems.size(), 1u) << c.pointer;
  EXPECT_EQ(problems[0].field, "car.json: " + c.field);
  EXPECT_EQ(problems[0].limit, c.limit);
}

INSTANTIATE_TEST_SUITE_P(
    PhysicalRanges, CarRangeTest,
    ::testing::Values(
        // The lap solver's limits: (22) and (28) with the efficiencies at least 1e-3.
        RangeCase{"/c_s", 1.2, "c_s", "0.001 <= c_s <= 1"},
        RangeCase{"/c_s", 0.0, "c_s", "0.001 <= c_s <= 1"},
        RangeCase{"/mass_car_kg", -5.0, "mass_car_kg", "0 < mass_car_kg <= 5000"},
        RangeCase{"/gravity_mps2", 1.62, "gravity_mps2", "9.7 <= gravity_mps2 <= 9.9"},
        RangeCase{"/cd1_kg", -1.0, "cd1_kg", "0 <= cd1_kg <= 1000"},
        RangeCase{"/h_lhv_j_per_kg", 0.0, "h_lhv_j_per_kg", "0 < h_lhv_j_per_kg <= 1.5e+08"},
        RangeCase{"/engine/eta_e_wg_open", 1.0, "engine/eta_e_wg_open",
                  "0.001 <= eta_e_wg_open < 1"},
        RangeCase{"/engine/p_e0_w", -1.0, "engine/p_e0_w", "0 <= p_e0_w <= 1e+06"},
        RangeCase{"/mgu_h/eta_h_wg_closed", 0.1, "mgu_h/eta_h_wg_closed",
                  "-1 < eta_h_wg_closed <= 0"},
        RangeCase{"/mgu_k/power_max_w", -1.0, "mgu_k/power_max_w", "0 <= power_max_w <= 2e+06"},
        RangeCase{"/battery/alpha_per_w", 1e-3, "battery/alpha_per_w", "0 <= alpha_per_w <= 1e-05"},
        RangeCase{"/envelope/traction/d3_n", 0.0, "envelope/traction/d3_n", "0 < d3_n <= 1e+06"},
        RangeCase{"/brake_balance/k_bb_tot", 0.0, "brake_balance/k_bb_tot", "0 < k_bb_tot <= 10"},
        // Limits that involve two fields.
        RangeCase{"/mass_nominal_kg", 2000.0, "mass_nominal_kg",
                  "0.5 x mass_car_kg <= mass_nominal_kg <= 2 x mass_car_kg"},
        RangeCase{"/brake_balance/k_bb_tot", 1.5, "brake_balance/k_bb_fric",
                  "k_bb_tot x k_bb_fric <= 1"},
        // A negative linear envelope term: the lap NLP needs the envelope (48)-(50) growing.
        RangeCase{"/envelope/traction/d2_n_s_per_m", -1000.0, "envelope/traction/d2_n_s_per_m",
                  "0 <= d2_n_s_per_m <= 10000"},
        RangeCase{"/mgu_k/alpha_per_w", 5e-6, "mgu_k/alpha_per_w",
                  "alpha_per_w x power_max_w < 0.5"},
        RangeCase{"/mgu_h/eta_h_wg_closed", -0.6, "mgu_h/eta_h_wg_closed", "eta_e + |eta_h| < 1"}));

TEST(CarLoader, EngineThatMakesNoPowerIsRejected) {
  json doc = public_car();
  doc["engine"]["eta_e_wg_closed"] = 0.0;
  doc["engine"]["eta_e_wg_open"] = 0.0;
  const auto problems = car_problems(doc);
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0].field, "car.json: engine/eta_e_wg_closed");
  EXPECT_EQ(problems[1].field, "car.json: engine/eta_e_wg_open");
  EXPECT_EQ(problems[1].limit, "0.001 <= eta_e_wg_open < 1");
}

TEST(CarLoader, AllProblemsAreReportedTogether) {
  json doc = public_car();
  doc["c_s"] = 2.0;
  doc["cd0_kg_per_m"] = -1.0;
  doc["extra"] = 1;
  try {
    api::car_from_json(doc, "car.json");
    FAIL() << "accepted a bad car";
  } catch (const engine::InputError& e) {
    EXPECT_EQ(e.problems().size(), 3u);
    const std::string what = e.what();
    EXPECT_NE(
        what.find("car.json: c_s: is 2, outside its allowed range (limit: 0.001 <= c_s <= 1)"),
        std::string::npos)
        << what;
    EXPECT_NE(what.find("car.json: cd0_kg_per_m"), std::string::npos);
    EXPECT_NE(what.find("car.json: extra"), std::string::npos);
  }
}

TEST(CarLoader, FileErrorsNameFileLineAndColumn) {
  const auto path = write_temp("syntax.json", "{\n  \"name\": \"x\",\n  \"c_s\": 0.95,,\n}\n");
  const auto problems = problems_of([&] { api::resolve_car(path.string(), "--car"); });
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].field.rfind(path.string() + ":3:", 0), 0u) << problems[0].field;
  EXPECT_NE(problems[0].message.find("invalid JSON"), std::string::npos);

  // A problem inside a file is named by the file's path and the JSON path.
  json doc = public_car();
  doc["c_s"] = 7;
  const auto bad = write_temp("bad-cs.json", doc.dump(2));
  const auto in_file = problems_of([&] { api::resolve_car(bad.string(), "--car"); });
  ASSERT_EQ(in_file.size(), 1u);
  EXPECT_EQ(in_file[0].field, bad.string() + ": c_s");
}

TEST(CarLoader, DuplicateKeysAreRejected) {
  std::string text = public_car().dump(2);
  text.insert(text.find("\"c_s\""), "\"c_s\": 0.5,\n  ");
  const auto path = write_temp("duplicate.json", text);
  const auto problems = problems_of([&] { api::resolve_car(path.string(), "--car"); });
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].field, path.string() + ": c_s");
  EXPECT_EQ(problems[0].message, "is given twice in one object");
}

TEST(CarLoader, UnknownNamesAndMissingFilesAreNamedByTheFlag) {
  auto problems = problems_of([] { api::resolve_car("f1-1950", "--car"); });
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].field, "--car");
  EXPECT_NE(problems[0].limit.find("f1-2021-public"), std::string::npos);
  problems = problems_of([] { api::resolve_car("/nonexistent/car.json", "--car"); });
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].field, "--car");
  EXPECT_NE(problems[0].message.find("/nonexistent/car.json"), std::string::npos);
}

TEST(CarLoader, TopLevelMustBeAnObject) {
  const auto problems = car_problems(json::array({1, 2}));
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].field, "car.json");
}

}  // namespace
}  // namespace pitwall
