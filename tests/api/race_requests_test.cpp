// The race request bodies and event files: strict JSON, every problem named by its path.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "api/race_use_cases.hpp"
#include "race_api_support.hpp"

namespace pitwall::race_api_test {
namespace {

using nlohmann::json;

std::vector<std::string> fields_of(const std::function<void()>& f) {
  std::vector<std::string> out;
  try {
    f();
  } catch (const engine::InputError& e) {
    for (const auto& p : e.problems()) out.push_back(p.field);
  }
  return out;
}

bool has(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

TEST(RaceRequests, APlanBodyIsReadWithItsDefaults) {
  const auto req = api::plan_request_from_json(
      json::parse(R"({"track": "bahrain", "laps": 57, "fuel_kg": 105.5, "pit_laps": [10, 35],
                      "maps": {"normal": "m.json"}, "post_evaluate": true})"),
      "body");
  EXPECT_EQ(req.race.laps, 57);
  EXPECT_EQ(req.race.fuel_kg, 105.5);
  EXPECT_FALSE(req.race.battery_init_mj);
  EXPECT_EQ(req.pit_laps, (std::vector<int>{10, 35}));
  EXPECT_EQ(req.race.maps.normal.file_or_id, "m.json");
  EXPECT_TRUE(req.post_evaluation.enabled);
  EXPECT_EQ(req.race.car, "f1-2021");
  // Errors later on name the body's paths.
  EXPECT_EQ(req.race.fields.fuel_kg, "body: fuel_kg");
  EXPECT_EQ(req.race.fields.map, "body: maps/normal");
}

TEST(RaceRequests, EveryProblemOfABodyIsReportedTogether) {
  const auto fields = fields_of([] {
    api::plan_request_from_json(
        json::parse(R"({"laps": 57.5, "fuel_kg": "lots", "pit_laps": [10, -3], "colour": "red",
                        "maps": {"normal": 3, "spare": "x"}})"),
        "body");
  });
  EXPECT_TRUE(has(fields, "body: laps")) << ::testing::PrintToString(fields);
  EXPECT_TRUE(has(fields, "body: fuel_kg"));
  EXPECT_TRUE(has(fields, "body: pit_laps/1"));
  EXPECT_TRUE(has(fields, "body: colour"));
  EXPECT_TRUE(has(fields, "body: maps/normal"));
  EXPECT_TRUE(has(fields, "body: maps/spare"));
}

TEST(RaceRequests, MpcStepNeedsItsMeasurements) {
  const auto fields = fields_of([] { api::mpc_step_request_from_json(json::object(), "body"); });
  EXPECT_TRUE(has(fields, "body: lap"));
  EXPECT_TRUE(has(fields, "body: fuel_used_mj"));
  EXPECT_TRUE(has(fields, "body: battery_mj"));
  const auto req = api::mpc_step_request_from_json(
      json::parse(R"({"lap": 12, "fuel_used_mj": 930, "battery_mj": 3.1,
                      "events": {"pit_stops": [{"in_lap": 20}],
                                 "forced": [{"lap": 13, "fuel_mj": 90}]}})"),
      "body");
  EXPECT_EQ(req.lap, 12);
  ASSERT_EQ(req.events.pit_stops.size(), 1u);
  EXPECT_EQ(req.events.pit_stops[0].in_lap, 20);
  ASSERT_EQ(req.events.forced.size(), 1u);
  EXPECT_DOUBLE_EQ(*req.events.forced[0].fuel_j, 90e6);
  EXPECT_FALSE(req.events.forced[0].battery_delta_j);
  // The engine's later errors on events are named by the members they were read from.
  EXPECT_EQ(req.race.fields.events.member_of("pit_stops[0].in_lap"),
            "body: events/pit_stops/0/in_lap");
  EXPECT_EQ(req.race.fields.events.member_of("forced[0].fuel_j"), "body: events/forced/0/fuel_mj");
}

TEST(RaceRequests, AnMpcSessionLapNamesTheMeasurementsMembers) {
  const json definition = {{"laps", 57}, {"pit_laps", {10, 35}}, {"maps", {{"normal", "n.json"}}}};
  // Missing or out of range: named as the client sent them, "fuel_mj" with its limit.
  std::vector<engine::FieldProblem> problems;
  try {
    api::mpc_lap_request_from_json(definition, {{"lap", 2}, {"fuel_mj", -1.0}, {"battery_mj", 3}},
                                   "body");
  } catch (const engine::InputError& e) {
    problems = e.problems();
  }
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].field, "body: fuel_mj");
  EXPECT_NE(problems[0].limit.find("fuel_mj"), std::string::npos) << problems[0].limit;
  EXPECT_EQ(fields_of([&] {
              api::mpc_lap_request_from_json(definition, {{"lap", 2}}, "body");
            }),
            (std::vector<std::string>{"body: fuel_mj", "body: battery_mj"}));
  // A measurement cannot redefine the race.
  EXPECT_EQ(fields_of([&] {
              api::mpc_lap_request_from_json(
                  definition, {{"lap", 2}, {"fuel_mj", 80}, {"battery_mj", 3}, {"laps", 10}},
                  "body");
            }),
            std::vector<std::string>{"body: laps"});
  // The definition's pit stops are known events; the step's later errors name fuel_mj too.
  const auto req = api::mpc_lap_request_from_json(
      definition, {{"lap", 2}, {"fuel_mj", 80}, {"battery_mj", 3}}, "body");
  EXPECT_EQ(req.race.laps, 57);
  EXPECT_DOUBLE_EQ(req.fuel_used_mj, 80.0);
  ASSERT_EQ(req.events.pit_stops.size(), 2u);
  EXPECT_EQ(req.events.pit_stops[1].in_lap, 35);
  EXPECT_EQ(req.race.fields.fuel_used_mj, "body: fuel_mj");
  EXPECT_EQ(req.race.fields.lap, "body: lap");
  EXPECT_EQ(req.race.fields.laps, "body: laps");
}

TEST(RaceRequests, EventFilesAreStrict) {
  auto fields = fields_of([] {
    api::race_events_from_json(
        json::parse(R"({"pit_stops": [{"in_lap": 3.5}, {"lap": 4}], "forced": [{"lap": 5}],
                        "safety_cars": {"first_lap": 2}})"),
        "ev.json");
  });
  EXPECT_TRUE(has(fields, "ev.json: pit_stops/0/in_lap")) << ::testing::PrintToString(fields);
  EXPECT_TRUE(has(fields, "ev.json: pit_stops/1/in_lap"));  // missing
  EXPECT_TRUE(has(fields, "ev.json: pit_stops/1/lap"));     // unknown
  EXPECT_TRUE(has(fields, "ev.json: forced/0/fuel_mj"));    // neither energy
  EXPECT_TRUE(has(fields, "ev.json: safety_cars"));
  // A scenario has the driver's overrides instead of forced allocations.
  fields = fields_of([] { api::scenario_from_json(json::parse(R"({"forced": []})"), "sc.json"); });
  EXPECT_TRUE(has(fields, "sc.json: forced"));
  const auto sc = api::scenario_from_json(
      json::parse(R"({"overrides": [{"lap": 45, "fuel_mj": 88, "battery_mj": -1}]})"), "sc.json");
  ASSERT_EQ(sc.overrides.size(), 1u);
  EXPECT_DOUBLE_EQ(*sc.overrides[0].battery_delta_j, -1e6);
  // Overtake laps (2026) are periods like safety cars, named where they were read.
  const auto ot = api::scenario_from_json(
      json::parse(R"({"overtakes": [{"first_lap": 45, "last_lap": 46}]})"), "sc.json");
  ASSERT_EQ(ot.overtakes.size(), 1u);
  EXPECT_EQ(ot.overtakes[0].first_lap, 45);
  EXPECT_EQ(ot.overtakes[0].last_lap, 46);
  fields = fields_of([] {
    api::race_events_from_json(json::parse(R"({"overtakes": [{"first_lap": 0, "last_lap": 2}]})"),
                               "ev.json");
  });
  EXPECT_TRUE(has(fields, "ev.json: overtakes/0/first_lap")) << ::testing::PrintToString(fields);
}

TEST(RaceRequests, SweepAndSimulateBodies) {
  const auto sweep = api::sweep_request_from_json(
      json::parse(R"({"from_kg": 95, "to_kg": 110, "points": 21, "refine": false})"), "body");
  EXPECT_EQ(sweep.from_kg, 95.0);
  EXPECT_EQ(sweep.points, 21);
  EXPECT_FALSE(sweep.refine);
  EXPECT_TRUE(
      has(fields_of([] { api::sweep_request_from_json(json::parse(R"({"points": 1})"), "body"); }),
          "body: points"));
  const auto sim = api::simulate_request_from_json(json::object(), "body");
  EXPECT_FALSE(sim.scenario);  // the paper's Fig. 14
  const auto sim2 = api::simulate_request_from_json(
      json::parse(R"({"scenario": {"pit_stops": [{"in_lap": 20}]}})"), "body");
  ASSERT_TRUE(sim2.scenario);
  EXPECT_EQ(sim2.scenario->pit_stops.size(), 1u);
}

TEST(RaceRequests, LapLists) {
  EXPECT_EQ(api::parse_lap_list("10,35", "--pit-laps"), (std::vector<int>{10, 35}));
  EXPECT_TRUE(api::parse_lap_list("", "--pit-laps").empty());
  for (const char* bad : {"10,", "ten", "10.5", "0", "3,-1", "10;35"}) {
    EXPECT_EQ(fields_of([&] { api::parse_lap_list(bad, "--pit-laps"); }),
              std::vector<std::string>{"--pit-laps"})
        << bad;
  }
}

}  // namespace
}  // namespace pitwall::race_api_test
