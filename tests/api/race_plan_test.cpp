// pitwall plan's use case on synthetic maps: the document's shape, the optimal plan against the
// heuristic (Fig. 12), pit stops, and bad input named with its field and limit.
#include <gtest/gtest.h>

#include <cmath>

#include "api/race_setup.hpp"
#include "api/race_use_cases.hpp"
#include "engine/race/race_solver.hpp"
#include "race_api_support.hpp"

namespace pitwall::race_api_test {
namespace {

using nlohmann::json;

const api::Report& plan57() {
  static const api::Report r = [] {
    api::PlanRequest req;
    req.race = bahrain();
    return api::plan_race(req);
  }();
  return r;
}

TEST(PlanUseCase, DocumentHoldsOptimalAndHeuristicPlansLapByLap) {
  const json& d = plan57().document;
  ASSERT_TRUE(d["ok"].get<bool>()) << d["failure"];
  EXPECT_EQ(d["laps"], 57);
  EXPECT_EQ(d["fuel_load_kg"], 110.0);  // the race allowance by default
  EXPECT_EQ(d["fuel_load_source"], "race fuel allowance");
  for (const char* plan : {"optimal", "heuristic"}) {
    const json& p = d[plan];
    ASSERT_TRUE(p["race_time_s"].is_number()) << plan;
    ASSERT_EQ(p["laps"].size(), 57u) << plan;
    double sum = 0.0;
    for (std::size_t i = 0; i < 57; ++i) {
      const json& l = p["laps"][i];
      for (const char* key : {"lap", "kind", "fuel_mj", "battery_mj", "battery_start_mj",
                              "fuel_used_start_mj", "mass_kg", "fuel_kg", "lap_time_s"})
        ASSERT_TRUE(l.contains(key)) << plan << " lap " << i + 1 << " " << key;
      EXPECT_EQ(l["lap"], static_cast<int>(i) + 1);
      sum += l["lap_time_s"].get<double>();
      if (i + 1 < 57) {
        // The dynamics (7) and (12) in the reported numbers.
        const json& next = p["laps"][i + 1];
        EXPECT_NEAR(next["battery_start_mj"].get<double>(),
                    l["battery_start_mj"].get<double>() + l["battery_mj"].get<double>(), 1e-9);
        EXPECT_NEAR(next["mass_kg"].get<double>(),
                    l["mass_kg"].get<double>() - l["fuel_mj"].get<double>() * 1e6 / kLhv, 1e-9);
      }
    }
    EXPECT_NEAR(sum, p["race_time_s"].get<double>(), 1e-6) << plan;
    // The race starts with a full battery (8) and the car plus the whole fuel load (13).
    EXPECT_DOUBLE_EQ(p["laps"][0]["battery_start_mj"].get<double>(), 4.0);
    EXPECT_DOUBLE_EQ(p["laps"][0]["mass_kg"].get<double>(), 752.0 + 110.0);
    // Both use the whole fuel load and empty the battery: the same energy, allocated differently.
    EXPECT_NEAR(p["fuel_mj"].get<double>(), 110.0 * kLhv * 1e-6, 1e-3) << plan;
    EXPECT_NEAR(p["battery_end_mj"].get<double>(), 0.0, 1e-6) << plan;
  }
  // The heuristic (69): the same energy in every lap.
  for (const json& l : d["heuristic"]["laps"]) {
    EXPECT_NEAR(l["fuel_mj"].get<double>(), 110.0 * kLhv * 1e-6 / 57, 1e-9);
    EXPECT_NEAR(l["battery_mj"].get<double>(), -4.0 / 57, 1e-9);
  }
}

TEST(PlanUseCase, OptimalIsFasterThanTheHeuristicAndFrontLoadsTheFuel) {
  const json& d = plan57().document;
  const double gain = d["gain_s"].get<double>();
  EXPECT_NEAR(
      gain, d["heuristic"]["race_time_s"].get<double>() - d["optimal"]["race_time_s"].get<double>(),
      1e-6);
  EXPECT_GT(gain, 0.5);  // the paper: > 2 s on its maps
  const json& laps = d["optimal"]["laps"];
  // Fig. 12: more fuel early (a lighter car sooner), less late.
  EXPECT_GT(laps[0]["fuel_mj"].get<double>(), laps[56]["fuel_mj"].get<double>() + 1.0);
  // ΔT_race after the last lap is the gain (68).
  const json& cmp = d["comparison"]["laps"];
  ASSERT_EQ(cmp.size(), 57u);
  EXPECT_NEAR(cmp[56]["race_time_diff_s"].get<double>(), gain, 1e-9);
  EXPECT_DOUBLE_EQ(cmp[0]["mass_diff_kg"].get<double>(), 0.0);
  EXPECT_EQ(d["optimal"]["status"], "optimal");
}

TEST(PlanUseCase, TablesHoldEveryLapAndTheGain) {
  const api::Report& r = plan57();
  ASSERT_EQ(r.tables.size(), 2u);
  EXPECT_EQ(r.tables[0].rows.size(), 57u);
  bool found = false;
  for (const auto& row : r.tables[1].rows) {
    if (row[0] == "race_time_s (map)") {
      found = true;
      EXPECT_NEAR(row[3].get<double>(), r.document["gain_s"].get<double>(), 1e-9);
    }
  }
  EXPECT_TRUE(found);
}

TEST(PlanUseCase, PitStopsUseTheInLapAndOutLapMaps) {
  api::PlanRequest req;
  req.race = bahrain_with_pit_maps();
  req.pit_laps = {35, 10};
  const json d = api::plan_race(req).document;
  ASSERT_TRUE(d["ok"].get<bool>()) << d["failure"];
  EXPECT_EQ(d["pit_laps"], json::array({10, 35}));
  const json& laps = d["optimal"]["laps"];
  EXPECT_EQ(laps[9]["kind"], "in_lap");
  EXPECT_EQ(laps[10]["kind"], "out_lap");
  EXPECT_EQ(laps[34]["kind"], "in_lap");
  EXPECT_EQ(laps[35]["kind"], "out_lap");
  EXPECT_EQ(laps[11]["kind"], "normal");
  EXPECT_EQ(d["maps"]["in_lap"]["variant"], "in-lap");
}

TEST(PlanUseCase, PitStopsWithoutTheirMapsSayHowToBuildThem) {
  api::PlanRequest req;
  req.race = bahrain();
  req.race.fields.in_lap_map = "--in-lap-map";
  req.pit_laps = {10};
  const Problem p = input_error([&] { api::plan_race(req); });
  EXPECT_EQ(p.field, "--in-lap-map");
  EXPECT_NE(p.message.find("pitwall map build --track bahrain --variant in-lap"), std::string::npos)
      << p.message;
  EXPECT_NE(p.message.find("--variant out-lap"), std::string::npos) << p.message;
  EXPECT_NE(p.message.find("lap 10"), std::string::npos) << p.message;
}

TEST(PlanUseCase, MapsAreFoundByTheirInputs) {
  // A map stored under the id of its inputs is found without naming it.
  const auto maps = map_files().dir / "cache" / "maps";
  std::filesystem::create_directories(maps);
  api::MapInputs in;
  auto prov = api::race_map_provenance(in);
  write_map(maps, "found-by-inputs", prov);
  api::PlanRequest req;
  req.race.laps = 20;
  req.race.fuel_kg = 40.0;
  const json d = api::plan_race(req).document;
  std::filesystem::remove(maps / "found-by-inputs.json");
  EXPECT_TRUE(d["ok"].get<bool>()) << d["failure"];
  EXPECT_EQ(d["maps"]["normal"]["found_by"], "inputs");
  EXPECT_EQ(d["maps"]["normal"]["map_id"], prov["map_id"]);
}

TEST(PlanUseCaseBadInput, EachNamesTheFieldAndTheLimit) {
  auto plan = [](auto edit) {
    api::PlanRequest req;
    req.race = bahrain();
    edit(req);
    return input_error([&] { api::plan_race(req); });
  };
  Problem p = plan([](api::PlanRequest& r) { r.race.laps = 0; });
  EXPECT_EQ(p.field, "laps");
  EXPECT_NE(p.limit.find("1 <= laps"), std::string::npos);

  p = plan([](api::PlanRequest& r) { r.race.fuel_kg = 115.0; });
  EXPECT_EQ(p.field, "fuel_kg");
  EXPECT_EQ(p.limit, "<= 110 kg");

  // Too little fuel to finish: how much is needed.
  p = plan([](api::PlanRequest& r) { r.race.fuel_kg = 70.0; });
  EXPECT_EQ(p.field, "fuel_kg");
  EXPECT_NE(p.message.find("too small to finish"), std::string::npos) << p.message;
  EXPECT_NE(p.limit.find(">= 88"), std::string::npos) << p.limit;  // 57 x 0.8 x 83.8 MJ

  p = plan([](api::PlanRequest& r) { r.race.fuel_kg = -1.0; });
  EXPECT_EQ(p.field, "fuel_kg");
  EXPECT_EQ(p.limit, ">= 0 kg");

  p = plan([](api::PlanRequest& r) { r.race.battery_init_mj = 4.5; });
  EXPECT_EQ(p.field, "battery_init_mj");
  EXPECT_NE(p.limit.find("4 MJ"), std::string::npos) << p.limit;

  p = plan([](api::PlanRequest& r) {
    r.race = bahrain_with_pit_maps();
    r.pit_laps = {57};
  });
  EXPECT_EQ(p.field, "pit_laps");
  EXPECT_EQ(p.limit, "1..56");

  p = plan([](api::PlanRequest& r) {
    r.race = bahrain_with_pit_maps();
    r.pit_laps = {20, 21};
  });
  EXPECT_EQ(p.field, "pit_laps");
  EXPECT_NE(p.message.find("overlap"), std::string::npos) << p.message;
}

TEST(PlanUseCaseBadInput, AMapOfAnotherTrackCarOrVariantIsRefused) {
  auto plan_with = [](const std::string& map, const std::string& car = "f1-2021") {
    api::PlanRequest req;
    req.race = bahrain();
    req.race.car = car;
    req.race.maps.normal.file_or_id = map;
    return input_error([&] { api::plan_race(req); });
  };
  Problem p = plan_with(map_files().spa);
  EXPECT_EQ(p.field, "maps/normal");
  EXPECT_NE(p.message.find("track 'spa'"), std::string::npos) << p.message;
  EXPECT_NE(p.limit.find("bahrain"), std::string::npos) << p.limit;

  p = plan_with(map_files().other_car);
  EXPECT_NE(p.message.find("car 'f1-2021-public'"), std::string::npos) << p.message;

  // Asked the other way round: the map is of f1-2021, the request names f1-2021-public.
  p = plan_with(map_files().normal, "f1-2021-public");
  EXPECT_NE(p.message.find("not for the requested 'f1-2021-public'"), std::string::npos)
      << p.message;

  p = plan_with(map_files().in_lap);
  EXPECT_NE(p.message.find("variant 'in-lap'"), std::string::npos) << p.message;

  p = plan_with(map_files().no_provenance);
  EXPECT_NE(p.message.find("no provenance"), std::string::npos) << p.message;
}

// The race NLP's KKT systems are factorised by the frontal LDLᵀ after the slack rows are
// eliminated (engine::RaceLinearSolver::kFrontal, the default); Ipopt's own MUMPS interface
// solves the same Newton systems, so both must find the same plan. On the shipped Bahrain maps
// of both eras, with and without two stops, and on the synthetic map.
engine::RaceProblem shipped_problem(const std::string& maps, const std::string& car,
                                    const std::string& rules, bool stops) {
  api::RaceBase base;
  base.car = car;
  base.regulations = rules;
  const std::string dir = std::string(PITWALL_SOURCE_DIR) + "/data/maps/" + maps;
  base.maps.normal.file_or_id = dir + "-default.json";
  base.maps.in_lap.file_or_id = dir + "-in-lap.json";
  base.maps.out_lap.file_or_id = dir + "-out-lap.json";
  const api::ResolvedRace race = api::resolve_race(
      base, {engine::LapKind::kNormal, engine::LapKind::kInLap, engine::LapKind::kOutLap});
  std::vector<engine::PitStop> pit_stops;
  if (stops) pit_stops = {{18}, {38}};
  return engine::race_problem(race.setup, engine::RaceEvents{pit_stops, {}, {}, {}});
}

void expect_same_plan_with_both_linear_solvers(const engine::RaceProblem& problem) {
  engine::RaceOptions mumps;
  mumps.linear_solver = engine::RaceLinearSolver::kMumps;
  const engine::RaceSolution frontal = engine::solve_race(problem);
  const engine::RaceSolution reference = engine::solve_race(problem, mumps);
  ASSERT_TRUE(frontal.ok()) << frontal.reason;
  ASSERT_TRUE(reference.ok()) << reference.reason;
  EXPECT_NEAR(frontal.plan.race_time_s, reference.plan.race_time_s, 1e-6);
  ASSERT_EQ(frontal.plan.laps.size(), reference.plan.laps.size());
  for (std::size_t i = 0; i < frontal.plan.laps.size(); ++i) {
    EXPECT_NEAR(frontal.plan.laps[i].fuel_j, reference.plan.laps[i].fuel_j, 1e3) << "lap " << i + 1;
    EXPECT_NEAR(frontal.plan.laps[i].battery_delta_j, reference.plan.laps[i].battery_delta_j, 1e3)
        << "lap " << i + 1;
  }
}

TEST(RaceLinearSolver, FrontalAndMumpsFindTheSamePlanOnTheShippedMaps) {
  for (const bool stops : {false, true}) {
    SCOPED_TRACE(stops ? "two stops" : "no stop");
    {
      SCOPED_TRACE("2014-2021 rules");
      expect_same_plan_with_both_linear_solvers(
          shipped_problem("bahrain", "f1-2021", "f1-2014-2021", stops));
    }
    {
      SCOPED_TRACE("2026 rules");
      expect_same_plan_with_both_linear_solvers(
          shipped_problem("bahrain-2026", "f1-2026", "f1-2026", stops));
    }
  }
}

TEST(RaceLinearSolver, FrontalAndMumpsFindTheSamePlanOnTheSyntheticMap) {
  api::RaceBase base = bahrain_with_pit_maps();
  const api::ResolvedRace race = api::resolve_race(
      base, {engine::LapKind::kNormal, engine::LapKind::kInLap, engine::LapKind::kOutLap});
  for (const std::vector<engine::PitStop>& stops :
       {std::vector<engine::PitStop>{}, std::vector<engine::PitStop>{{25}}}) {
    SCOPED_TRACE(stops.size());
    expect_same_plan_with_both_linear_solvers(
        engine::race_problem(race.setup, engine::RaceEvents{stops, {}, {}, {}}));
  }
}

}  // namespace
}  // namespace pitwall::race_api_test
