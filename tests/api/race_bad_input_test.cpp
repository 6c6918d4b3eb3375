// Bad input to the race use cases (the server's and the CLI's path): the
// least fuel load that finishes, an infeasible plan with its binding constraint, maps of another
// track or car for every command, N < 1, events on laps that do not exist.
#include <gtest/gtest.h>

#include <cmath>

#include "api/race_use_cases.hpp"
#include "race_api_support.hpp"

namespace pitwall::race_api_test {
namespace {

using nlohmann::json;

TEST(RaceBadInput, TooLittleFuelNamesTheExactMinimumThatFinishes) {
  // The map's least fuel is 80 % of 83.8 MJ per lap: 57 laps need 88.0 kg (its lowest mass is
  // the car's, so nothing else binds).
  const double minimum = 57 * 0.8 * kNominalFuelJ / kLhv;
  api::PlanRequest req;
  req.race = bahrain();
  req.race.fuel_kg = minimum - 0.1;
  const Problem p = input_error([&] { api::plan_race(req); });
  EXPECT_EQ(p.field, "fuel_kg");
  EXPECT_NE(p.message.find("too small to finish"), std::string::npos) << p.message;
  EXPECT_NE(p.message.find("the least fuel load that finishes is 88.000 kg"), std::string::npos)
      << p.message;
  EXPECT_EQ(p.limit, ">= 88.00 kg");
  // 0.1 kg above it the plan solves, every lap near the map's least fuel.
  req.race.fuel_kg = minimum + 0.1;
  const json d = api::plan_race(req).document;
  ASSERT_TRUE(d["ok"].get<bool>()) << d["failure"];
  EXPECT_GE(d["optimal"]["laps"].back()["mass_kg"].get<double>(), 752.0 - 1e-9);
}

TEST(RaceBadInput, TheSweepReportsTheFinishingRangeNotAnError) {
  api::SweepRequest req;
  req.race = bahrain();
  req.from_kg = 80.0;
  req.to_kg = 100.0;
  req.points = 3;  // 80, 90, 100
  req.refine = false;
  const json d = api::sweep_fuel(req).document;
  ASSERT_TRUE(d["ok"].get<bool>()) << d["failure"];
  EXPECT_NEAR(d["minimum_fuel_load_kg"].get<double>(), 57 * 0.8 * kNominalFuelJ / kLhv, 1e-6);
  EXPECT_TRUE(d["maximum_fuel_load_kg"].is_number());
  EXPECT_EQ(d["points"][0]["status"], "infeasible");
  EXPECT_EQ(d["points"][1]["status"], "optimal");
}

TEST(RaceBadInput, AnInfeasiblePlanIsReportedWithItsBindingConstraint) {
  // One lap from an empty battery, 3 MJ required at the flag: the map charges at most 2 MJ.
  api::PlanRequest req;
  req.race = bahrain(1);
  req.race.battery_init_mj = 0.0;
  req.race.final_battery_min_mj = 3.0;
  const api::Report r = api::plan_race(req);
  const json& d = r.document;
  EXPECT_FALSE(d["ok"].get<bool>());
  EXPECT_EQ(d["optimal"]["status"], "infeasible");
  const std::string binding = d["optimal"]["binding_constraint"].get<std::string>();
  EXPECT_EQ(binding.rfind("(9) final battery", 0), 0u) << binding;
  EXPECT_NE(d["failure"].get<std::string>().find("binding constraint (9)"), std::string::npos)
      << d["failure"];
  EXPECT_TRUE(d["gain_s"].is_null());  // never returned as if it were optimal
  EXPECT_TRUE(d["optimal"]["laps"].empty()) << d["optimal"]["laps"];
  EXPECT_FALSE(api::race_failure(r).empty());
}

TEST(RaceBadInput, AMapOfAnotherTrackOrCarIsRefusedByEveryCommand) {
  {
    api::SweepRequest req;
    req.race = bahrain();
    req.race.maps.normal.file_or_id = map_files().spa;
    const Problem p = input_error([&] { api::sweep_fuel(req); });
    EXPECT_EQ(p.field, "maps/normal");
    EXPECT_NE(p.message.find("track 'spa'"), std::string::npos) << p.message;
  }
  {
    api::MpcStepRequest req;
    req.race = bahrain();
    req.race.maps.normal.file_or_id = map_files().other_car;
    req.lap = 20;
    req.fuel_used_mj = 1600.0;
    req.battery_mj = 3.0;
    const Problem p = input_error([&] { api::mpc_step(req); });
    EXPECT_EQ(p.field, "maps/normal");
    EXPECT_NE(p.message.find("car 'f1-2021-public'"), std::string::npos) << p.message;
  }
  {
    api::SimulateRequest req;
    req.race = bahrain();
    req.race.maps.normal.file_or_id = map_files().spa;
    engine::SimulationScenario none;
    req.scenario = none;
    const Problem p = input_error([&] { api::simulate_mpc(req); });
    EXPECT_EQ(p.field, "maps/normal");
  }
}

TEST(RaceBadInput, NoLapsAndEventsOnLapsThatDoNotExist) {
  api::MpcStepRequest step;
  step.race = bahrain();
  step.race.laps = 0;
  step.lap = 1;
  Problem p = input_error([&] { api::mpc_step(step); });
  EXPECT_EQ(p.field, "laps");
  EXPECT_NE(p.limit.find("1 <= laps"), std::string::npos) << p.limit;

  api::SweepRequest sweep;
  sweep.race = bahrain();
  sweep.race.laps = -3;
  p = input_error([&] { api::sweep_fuel(sweep); });
  EXPECT_EQ(p.field, "laps");

  // Forced allocations on laps 0 and 58 of a 57-lap race.
  step = api::MpcStepRequest{};
  step.race = bahrain();
  // The member the events' reader bound the lap to (api::race_events_from_json).
  step.race.fields.events.bind("forced[0].lap", {"events.json: forced/0/lap", "lap", 1.0}, true);
  step.lap = 20;
  step.fuel_used_mj = 1600.0;
  step.battery_mj = 3.0;
  step.events.forced = {{58, std::nullopt, -1e6}};
  p = input_error([&] { api::mpc_step(step); });
  EXPECT_EQ(p.field, "events.json: forced/0/lap");
  EXPECT_EQ(p.limit, "1..57");
  step.events.forced = {{0, std::nullopt, -1e6}};
  p = input_error([&] { api::mpc_step(step); });
  EXPECT_EQ(p.field, "events.json: forced/0/lap");
  EXPECT_EQ(p.limit, "1..57");
}

}  // namespace
}  // namespace pitwall::race_api_test
