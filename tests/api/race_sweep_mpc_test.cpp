// pitwall sweep, mpc step and mpc simulate's use cases on synthetic maps.
#include <gtest/gtest.h>

#include <cmath>

#include "api/race_use_cases.hpp"
#include "race_api_support.hpp"

namespace pitwall::race_api_test {
namespace {

using nlohmann::json;

TEST(SweepUseCase, TheCurveItsOptimumAndTheFuelThatCannotFinish) {
  api::SweepRequest req;
  req.race = bahrain();
  req.from_kg = 84.0;
  req.to_kg = 110.0;
  req.points = 5;  // 84, 90.5, 97, 103.5, 110
  const json d = api::sweep_fuel(req).document;
  ASSERT_TRUE(d["ok"].get<bool>()) << d["failure"];
  ASSERT_EQ(d["points"].size(), 5u);
  // 84 kg cannot finish (the map's least fuel per lap is 80 % of 83.8 MJ): a point of the
  // curve, not an error, and the least fuel load that does is reported.
  EXPECT_EQ(d["points"][0]["status"], "infeasible");
  EXPECT_TRUE(d["points"][0]["race_time_s"].is_null());
  EXPECT_NEAR(d["minimum_fuel_load_kg"].get<double>(), 57 * 0.8 * kNominalFuelJ / kLhv, 0.05);
  // On this map more fuel is always faster within the tank: the optimum is the range's end,
  // and it is flagged.
  double last = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < 5; ++i) {
    const double t = d["points"][i]["race_time_s"].get<double>();
    EXPECT_LT(t, last) << i;
    last = t;
  }
  EXPECT_NEAR(d["optimal_fuel_load_kg"].get<double>(), 110.0, 0.1);
  EXPECT_LE(d["optimal_race_time_s"].get<double>(), last + 1e-6);
  EXPECT_TRUE(d["optimum_at_edge"].get<bool>());
  EXPECT_TRUE(d["sensitivity"]["minus_5pct_cost_s"].get<double>() > 0.0);
  // 110 kg is the rules' allowance: that is the answer, not a range to widen.
  EXPECT_EQ(d["optimum_edge"], "upper");
  EXPECT_NE(d["advice"].get<std::string>().find("the maximum allowed fuel load (110.00 kg) is "
                                                "optimal"),
            std::string::npos)
      << d["advice"];
}

TEST(SweepUseCase, ByDefaultTheRangeRunsFromTheLeastFuelThatFinishesToTheLimit) {
  api::SweepRequest req;
  req.race = bahrain();
  req.points = 3;
  req.refine = false;
  const json d = api::sweep_fuel(req).document;
  ASSERT_TRUE(d["ok"].get<bool>()) << d["failure"];
  const double least = d["minimum_fuel_load_kg"].get<double>();
  EXPECT_NEAR(d["sweep"]["from_kg"].get<double>(), std::ceil(least * 10.0) / 10.0, 1e-9);
  EXPECT_GE(d["sweep"]["from_kg"].get<double>(), least);
  EXPECT_DOUBLE_EQ(d["sweep"]["to_kg"].get<double>(), d["fuel_load_max_kg"].get<double>());
  // Every point finishes: none is wasted below the least fuel load.
  for (const json& p : d["points"]) EXPECT_NE(p["status"], "infeasible") << p;
}

TEST(SweepUseCase, AnOptimumAtAnEndTheUserChoseSaysToWidenTheRange) {
  api::SweepRequest req;
  req.race = bahrain();
  req.from_kg = 95.0;
  req.to_kg = 100.0;
  req.points = 3;
  req.refine = false;
  const json d = api::sweep_fuel(req).document;
  ASSERT_TRUE(d["ok"].get<bool>()) << d["failure"];
  EXPECT_EQ(d["optimum_edge"], "upper");
  const std::string advice = d["advice"].get<std::string>();
  EXPECT_NE(advice.find("top of the range (100.00 kg): widen it, up to the 110.00 kg allowed"),
            std::string::npos)
      << advice;
}

TEST(SweepUseCase, BadRangesNameTheirEnd) {
  auto sweep = [](std::optional<double> from, std::optional<double> to, int points = 5) {
    api::SweepRequest req;
    req.race = bahrain();
    req.from_kg = from;
    req.to_kg = to;
    req.points = points;
    return input_error([&] { api::sweep_fuel(req); });
  };
  EXPECT_EQ(sweep(95.0, 120.0).field, "to_kg");
  EXPECT_EQ(sweep(100.0, 95.0).field, "from_kg");
  EXPECT_EQ(sweep(95.0, 110.0, 1).field, "points");
}

// The state of the optimal plan at the start of lap k.
struct State {
  double fuel_used_mj, battery_mj, fuel_mj, battery_delta_mj;
};
State optimal_state(int k) {
  static const json plan = [] {
    api::PlanRequest req;
    req.race = bahrain();
    return api::plan_race(req).document["optimal"];
  }();
  const json& l = plan["laps"][k - 1];
  return {l["fuel_used_start_mj"].get<double>(), l["battery_start_mj"].get<double>(),
          l["fuel_mj"].get<double>(), l["battery_mj"].get<double>()};
}

TEST(MpcStepUseCase, FromThePlansOwnStateItKeepsThePlan) {
  // Principle of optimality: Problem 3 from the optimal plan's state at lap k returns the
  // rest of that plan.
  for (int k : {1, 20}) {
    const State s = optimal_state(k);
    api::MpcStepRequest req;
    req.race = bahrain();
    req.lap = k;
    req.fuel_used_mj = s.fuel_used_mj;
    req.battery_mj = s.battery_mj;
    const json d = api::mpc_step(req).document;
    ASSERT_TRUE(d["ok"].get<bool>()) << d["failure"];
    EXPECT_EQ(d["plan"]["laps"].size(), static_cast<std::size_t>(57 - k + 1));
    EXPECT_EQ(d["plan"]["laps"][0]["lap"], k);
    EXPECT_NEAR(d["targets"]["fuel_mj"].get<double>(), s.fuel_mj, 0.02) << "lap " << k;
    EXPECT_NEAR(d["targets"]["battery_mj"].get<double>(), s.battery_delta_mj, 0.02) << "lap " << k;
  }
}

TEST(MpcStepUseCase, KnownEventsShapeThePlan) {
  api::MpcStepRequest req;
  req.race = bahrain_with_pit_maps();
  req.lap = 20;
  req.fuel_used_mj = optimal_state(20).fuel_used_mj;
  req.battery_mj = 3.0;
  req.events = api::race_events_from_json(
      json::parse(R"({"pit_stops": [{"in_lap": 30}], "forced": [{"lap": 25, "battery_mj": -1}]})"),
      "events.json");
  const json d = api::mpc_step(req).document;
  ASSERT_TRUE(d["ok"].get<bool>()) << d["failure"];
  const json& laps = d["plan"]["laps"];
  EXPECT_EQ(laps[10]["kind"], "in_lap");  // lap 30
  EXPECT_EQ(laps[11]["kind"], "out_lap");
  EXPECT_DOUBLE_EQ(laps[5]["battery_mj"].get<double>(), -1.0);  // lap 25, forced
  EXPECT_TRUE(laps[5]["forced"].get<bool>());
  EXPECT_DOUBLE_EQ(laps[0]["battery_start_mj"].get<double>(), 3.0);
}

TEST(MpcStepUseCase, BadMeasurementsAndEventsAreNamed) {
  auto step = [](auto edit) {
    api::MpcStepRequest req;
    req.race = bahrain_with_pit_maps();
    // What the events' reader binds (api::race_events_from_json of events.json).
    auto& events = req.race.fields.events;
    for (const auto& [field, member] :
         {std::pair<const char*, const char*>{"pit_stops[0].in_lap", "pit_stops/0/in_lap"},
          {"pit_stops[1].in_lap", "pit_stops/1/in_lap"},
          {"forced[0].fuel_j", "forced/0/fuel_mj"}}) {
      events.bind(field, {std::string("events.json: ") + member, field, 1.0}, true);
    }
    req.lap = 20;
    req.fuel_used_mj = 1600.0;
    req.battery_mj = 3.0;
    edit(req);
    return input_error([&] { api::mpc_step(req); });
  };
  Problem p = step([](api::MpcStepRequest& r) { r.battery_mj = 4.2; });
  EXPECT_EQ(p.field, "battery_mj");
  EXPECT_NE(p.limit.find("4 MJ"), std::string::npos) << p.limit;
  p = step([](api::MpcStepRequest& r) { r.battery_mj = -0.1; });
  EXPECT_EQ(p.field, "battery_mj");
  p = step([](api::MpcStepRequest& r) { r.lap = 58; });
  EXPECT_EQ(p.field, "lap");
  EXPECT_EQ(p.limit, "1..57");
  // Used so much that the rest cannot be finished: how much may have been used.
  p = step([](api::MpcStepRequest& r) { r.fuel_used_mj = 4700.0; });
  EXPECT_EQ(p.field, "fuel_used_mj");
  EXPECT_NE(p.limit.find("MJ used"), std::string::npos) << p.limit;
  p = step([](api::MpcStepRequest& r) { r.events.pit_stops = {{60}}; });
  EXPECT_EQ(p.field, "events.json: pit_stops/0/in_lap");
  EXPECT_EQ(p.limit, "1..56");
  p = step([](api::MpcStepRequest& r) { r.events.pit_stops = {{30}, {31}}; });
  EXPECT_EQ(p.field, "events.json: pit_stops/1/in_lap");
  p = step([](api::MpcStepRequest& r) { r.events.forced = {{40, 500e6, std::nullopt}}; });
  EXPECT_EQ(p.field, "events.json: forced/0/fuel_mj");
  p = step([](api::MpcStepRequest& r) { r.events.safety_cars = {{30, 32}}; });
  EXPECT_EQ(p.field, "maps/safety_car");
  // Overtake laps under rules without an Overtake curve (the 2014-21 rules of these maps).
  p = step([](api::MpcStepRequest& r) { r.events.overtakes = {{30, 31}}; });
  EXPECT_EQ(p.field, "maps/overtake");
  EXPECT_NE(p.message.find("Overtake curve"), std::string::npos) << p.message;
  EXPECT_NE(p.message.find("lap 30"), std::string::npos) << p.message;
}

TEST(SimulateUseCase, Figure14ScenarioMpcStaysCloseToTheNonCausalOptimum) {
  api::SimulateRequest req;
  req.race = bahrain_with_pit_maps();
  const json d = api::simulate_mpc(req).document;
  ASSERT_TRUE(d["ok"].get<bool>()) << d["failure"];
  EXPECT_TRUE(d["completed"].get<bool>());
  EXPECT_EQ(d["scenario"]["pit_stops"], json::parse(R"([{"in_lap": 10}, {"in_lap": 35}])"));
  ASSERT_EQ(d["scenario"]["overrides"].size(), 2u);
  EXPECT_EQ(d["scenario"]["overrides"][0]["lap"], 45);
  const json& steps = d["steps"];
  ASSERT_EQ(steps.size(), 57u);
  EXPECT_TRUE(steps[44]["overridden"].get<bool>());
  EXPECT_TRUE(steps[45]["overridden"].get<bool>());
  EXPECT_FALSE(steps[46]["overridden"].get<bool>());
  // The driver's allocation is driven, not the MPC's: heavy battery use.
  const double overtake_mj = d["scenario"]["overrides"][0]["battery_mj"].get<double>();
  EXPECT_DOUBLE_EQ(d["mpc"]["laps"][44]["battery_mj"].get<double>(), overtake_mj);
  EXPECT_LE(overtake_mj, -0.5);
  EXPECT_EQ(d["mpc"]["laps"][9]["kind"], "in_lap");
  // The non-causal plan knows everything in advance: the MPC cannot beat it (by more than
  // the solver's tolerance), and reacting lap by lap costs little (the paper: ~0.1 s).
  const double diff = d["race_time_difference_s"].get<double>();
  EXPECT_GT(diff, -1e-3);
  EXPECT_LT(diff, 1.0);
  EXPECT_NEAR(d["comparison"]["total_s"].get<double>(), -diff, 1e-6);
  // Both races use the same fuel, and the battery stays in its window.
  EXPECT_NEAR(d["mpc"]["fuel_mj"].get<double>(), d["non_causal"]["fuel_mj"].get<double>(), 1e-3);
  for (const json& l : d["mpc"]["laps"]) {
    EXPECT_GE(l["battery_start_mj"].get<double>(), -1e-9);
    EXPECT_LE(l["battery_start_mj"].get<double>(), 4.0 + 1e-9);
  }
}

TEST(SimulateUseCase, WithoutEventsTheMpcReproducesTheOpenLoopPlan) {
  api::SimulateRequest req;
  req.race = bahrain();
  req.scenario = engine::SimulationScenario{};
  const json d = api::simulate_mpc(req).document;
  ASSERT_TRUE(d["ok"].get<bool>()) << d["failure"];
  EXPECT_NEAR(d["race_time_difference_s"].get<double>(), 0.0, 1e-3);
}

TEST(SimulateUseCase, AScenarioOnLapsThatDoNotExistIsNamed) {
  api::SimulateRequest req;
  req.race = bahrain_with_pit_maps();
  req.scenario = api::scenario_from_json(
      json::parse(R"({"overrides": [{"lap": 45, "battery_mj": -1}, {"lap": 58, "fuel_mj": 80}]})"),
      "scenario.json", &req.race.fields.scenario);
  const Problem p = input_error([&] { api::simulate_mpc(req); });
  EXPECT_EQ(p.field, "scenario.json: overrides/1/lap");
  EXPECT_EQ(p.limit, "1..57");
}

}  // namespace
}  // namespace pitwall::race_api_test
