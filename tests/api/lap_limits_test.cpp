// A lap request's limited members are checked once, against the engine's tables: each is
// refused just beyond its row's edges and accepted on them, named by the request's field, in
// the table's wording.
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "api/lap_use_case.hpp"
#include "engine/model/error.hpp"

namespace pitwall {
namespace {

std::vector<engine::FieldProblem> problems_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const engine::InputError& e) {
    return e.problems();
  }
  return {};
}

api::LapRequest bahrain() {
  api::LapRequest req;
  req.track = "bahrain";
  req.step_m = 20.0;
  req.fields.step_m = "--step-m";
  req.fields.laps = "--laps";
  req.fields.fuel_mj = "--fuel-mj";
  req.fields.time_limit_s = "--time-limit-s";
  return req;
}

// The problems resolving `req` gives (no solve).
std::vector<engine::FieldProblem> resolve(const api::LapRequest& req) {
  return problems_of([&] { api::resolve_lap(req); });
}

void expect_refused(const api::LapRequest& req, const std::string& field,
                    const std::string& limit) {
  const auto problems = resolve(req);
  ASSERT_EQ(problems.size(), 1u) << field;
  EXPECT_EQ(problems[0].field, field);
  EXPECT_EQ(problems[0].limit, limit);
  EXPECT_NE(problems[0].message.find("outside its allowed range"), std::string::npos)
      << problems[0].message;
}

TEST(LapLimits, TheStepIsTheTrackSamplingsRow) {
  for (const double bad : {0.4995, 50.05}) {
    auto req = bahrain();
    req.step_m = bad;
    expect_refused(req, "--step-m", "0.5 <= step_m <= 50");
  }
  for (const double good : {0.5, 50.0}) {
    auto req = bahrain();
    req.step_m = good;
    EXPECT_TRUE(resolve(req).empty()) << good;
  }
}

TEST(LapLimits, TheRaceLapsAreTheRacesRow) {
  for (const int bad : {0, 201}) {
    auto req = bahrain();
    req.laps = bad;
    expect_refused(req, "--laps", "1 <= laps <= 200");
  }
  for (const int good : {1, 200}) {
    auto req = bahrain();
    req.laps = good;
    req.fuel_mj = 80.0;  // one lap's nominal fuel would be the whole race's
    EXPECT_TRUE(resolve(req).empty()) << good;
  }
}

TEST(LapLimits, TheFuelAllocationIsTheLapInputsRow) {
  for (const double bad : {0.0, 500.5}) {
    auto req = bahrain();
    req.fuel_mj = bad;
    expect_refused(req, "--fuel-mj", "0 < fuel_mj <= 500");
  }
  auto req = bahrain();
  req.fuel_mj = 500.0;
  EXPECT_TRUE(resolve(req).empty());
  // A compare lap's allocation against the same row, at its own field.
  req = bahrain();
  req.compare = api::LapParameters{};
  req.compare->fuel_mj = 900.0;
  expect_refused(req, "compare.fuel_mj", "0 < fuel_mj <= 500");
}

TEST(LapLimits, TheTimeLimitIsTheSolveBudgetsRow) {
  for (const double bad : {0.0, 3600.5}) {
    auto req = bahrain();
    req.time_limit_s = bad;
    expect_refused(req, "--time-limit-s", "0 < time_limit_s <= 3600");
  }
  auto req = bahrain();
  req.time_limit_s = 3600.0;
  EXPECT_TRUE(resolve(req).empty());
}

TEST(LapLimits, TheQssMethodChecksTheSameRows) {
  auto req = bahrain();
  req.method = "qss";
  req.step_m = 0.1;
  req.laps = 0;
  const auto problems = problems_of([&] { api::compute_lap(req); });
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0].field, "--step-m");
  EXPECT_EQ(problems[1].field, "--laps");
}

}  // namespace
}  // namespace pitwall
