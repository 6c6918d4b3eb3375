// The race presenters: typed results (api/race_results.hpp) and their Reports. Every table cell
// is the document's value it shows, and the document is made from the typed result, so
// changing the result changes both.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "api/race_presenters.hpp"
#include "api/race_use_cases.hpp"
#include "race_api_support.hpp"

namespace pitwall::race_api_test {
namespace {

using nlohmann::json;

const api::PlanResult& plan_result() {
  static const api::PlanResult r = [] {
    api::PlanRequest req;
    req.race = bahrain();
    return api::compute_plan(req);
  }();
  return r;
}

// The column of a table by its header.
std::size_t column(const api::Table& t, const std::string& name) {
  for (std::size_t c = 0; c < t.columns.size(); ++c)
    if (t.columns[c] == name) return c;
  ADD_FAILURE() << "no column " << name << " in " << t.title;
  return 0;
}

const std::vector<json>* row_of(const api::Table& t, const std::string& quantity) {
  for (const auto& row : t.rows)
    if (row[0] == quantity) return &row;
  ADD_FAILURE() << "no row " << quantity << " in " << t.title;
  return nullptr;
}

TEST(RacePresenters, APlanTableCellIsTheDocumentValueOfItsLap) {
  const api::Report r = api::plan_report(plan_result());
  const json& d = r.document;
  ASSERT_TRUE(d["ok"].get<bool>()) << d["failure"];
  ASSERT_EQ(r.tables.size(), 2u);
  const api::Table& laps = r.tables[0];
  // Each column and where its value is, written out here rather than taken from the presenter.
  const std::map<std::string, std::pair<std::string, std::string>> source = {
      {"lap", {"optimal", "lap"}},
      {"kind", {"optimal", "kind"}},
      {"optimal_fuel_mj", {"optimal", "fuel_mj"}},
      {"optimal_battery_mj", {"optimal", "battery_mj"}},
      {"optimal_battery_start_mj", {"optimal", "battery_start_mj"}},
      {"optimal_mass_kg", {"optimal", "mass_kg"}},
      {"optimal_lap_time_s", {"optimal", "lap_time_s"}},
      {"heuristic_fuel_mj", {"heuristic", "fuel_mj"}},
      {"heuristic_battery_mj", {"heuristic", "battery_mj"}},
      {"heuristic_battery_start_mj", {"heuristic", "battery_start_mj"}},
      {"heuristic_mass_kg", {"heuristic", "mass_kg"}},
      {"heuristic_lap_time_s", {"heuristic", "lap_time_s"}},
      {"lap_time_diff_s", {"comparison", "lap_time_diff_s"}},
      {"race_time_diff_s", {"comparison", "race_time_diff_s"}},
  };
  ASSERT_EQ(laps.columns.size(), source.size());
  ASSERT_EQ(laps.rows.size(), d["optimal"]["laps"].size());
  ASSERT_EQ(laps.rows.size(), 57u);
  for (std::size_t i = 0; i < laps.rows.size(); ++i) {
    for (const auto& [name, at] : source) {
      const json& want = d[at.first]["laps"][i][at.second];
      EXPECT_EQ(laps.rows[i][column(laps, name)], want) << name << ", lap " << i + 1;
    }
  }
  // The summary: both plans' totals and their difference, heuristic - optimal.
  const api::Table& summary = r.tables[1];
  for (const auto& [quantity, key] :
       std::map<std::string, std::string>{{"race_time_s (map)", "race_time_s"},
                                          {"fuel_mj", "fuel_mj"},
                                          {"fuel_left_kg", "fuel_left_kg"},
                                          {"battery_end_mj", "battery_end_mj"},
                                          {"mass_end_kg", "mass_end_kg"}}) {
    const auto* row = row_of(summary, quantity);
    ASSERT_NE(row, nullptr);
    EXPECT_EQ((*row)[1], d["optimal"][key]) << quantity;
    EXPECT_EQ((*row)[2], d["heuristic"][key]) << quantity;
    EXPECT_NEAR((*row)[3].get<double>(),
                d["heuristic"][key].get<double>() - d["optimal"][key].get<double>(), 1e-9)
        << quantity;
  }
  const auto* solver = row_of(summary, "solver");
  ASSERT_NE(solver, nullptr);
  EXPECT_EQ((*solver)[1], d["optimal"]["diagnostics"]["summary"]);
  EXPECT_EQ((*solver)[1].get<std::string>().rfind("optimal, ", 0), 0u) << (*solver)[1];
}

TEST(RacePresenters, ComputePlanReturnsTheOptimalPlanTheDocumentHolds) {
  const api::PlanResult& result = plan_result();
  ASSERT_TRUE(result.optimal.ok());
  ASSERT_TRUE(result.comparison.has_value());
  EXPECT_FALSE(result.post.has_value());
  EXPECT_EQ(result.optimal.plan.laps.size(), 57u);
  const json d = api::plan_report(result).document;
  EXPECT_EQ(d["optimal"]["race_time_s"].get<double>(), result.optimal.plan.race_time_s);
  EXPECT_EQ(d["heuristic"]["race_time_s"].get<double>(), result.heuristic.race_time_s);
  EXPECT_EQ(d["gain_s"].get<double>(), result.comparison->total_s);
  // plan_race is compute_plan presented: the same solve, the same race time.
  api::PlanRequest req;
  req.race = bahrain();
  const json again = api::plan_race(req).document;
  EXPECT_EQ(again["optimal"]["race_time_s"], d["optimal"]["race_time_s"]);
  EXPECT_EQ(again["optimal"]["laps"], d["optimal"]["laps"]);
}

TEST(RacePresenters, TheTablesShowWhatTheResultSays) {
  // A result changed by hand: the document and the tables both follow it.
  api::PlanResult result = plan_result();
  result.optimal.plan.laps[3].fuel_j = 12.5e6;
  result.heuristic.race_time_s = 6000.0;
  const api::Report r = api::plan_report(result);
  EXPECT_EQ(r.document["optimal"]["laps"][3]["fuel_mj"].get<double>(), 12.5);
  EXPECT_EQ(r.tables[0].rows[3][column(r.tables[0], "optimal_fuel_mj")].get<double>(), 12.5);
  const auto* row = row_of(r.tables[1], "race_time_s (map)");
  ASSERT_NE(row, nullptr);
  EXPECT_EQ((*row)[2].get<double>(), 6000.0);
  EXPECT_EQ((*row)[3].get<double>(), 6000.0 - result.optimal.plan.race_time_s);
}

TEST(RacePresenters, AnUnsolvedPlanShowsTheHeuristicAlone) {
  api::PlanResult result = plan_result();
  result.optimal.status = engine::RaceStatus::kInfeasible;
  result.optimal.reason = "made up";
  result.comparison.reset();
  const api::Report r = api::plan_report(result);
  EXPECT_FALSE(r.document["ok"].get<bool>());
  EXPECT_TRUE(r.document["gain_s"].is_null());
  EXPECT_FALSE(r.document.contains("comparison"));
  ASSERT_EQ(r.tables.size(), 1u);
  const api::Table& t = r.tables[0];
  ASSERT_EQ(t.rows.size(), 57u);
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    for (const char* key :
         {"lap", "kind", "fuel_mj", "battery_mj", "battery_start_mj", "mass_kg", "lap_time_s"})
      EXPECT_EQ(t.rows[i][column(t, key)], r.document["heuristic"]["laps"][i][key]) << key;
  }
}

TEST(RacePresenters, SweepAndMpcStepTablesViewTheirDocuments) {
  api::SweepRequest sweep;
  sweep.race = bahrain();
  sweep.from_kg = 84.0;
  sweep.to_kg = 110.0;
  sweep.points = 3;
  sweep.refine = false;
  const api::SweepResult s = api::compute_sweep(sweep);
  const api::Report sr = api::sweep_report(s);
  const json& sd = sr.document;
  ASSERT_EQ(sr.tables[0].rows.size(), s.sweep.points.size());
  for (std::size_t i = 0; i < s.sweep.points.size(); ++i) {
    const auto& row = sr.tables[0].rows[i];
    EXPECT_EQ(row[0], sd["points"][i]["fuel_load_kg"]);
    EXPECT_EQ(row[2], sd["points"][i]["race_time_s"]);
    EXPECT_EQ(row[3], sd["points"][i]["vs_optimum_s"]);
    EXPECT_EQ(row[5], sd["points"][i]["iterations"]);
  }
  EXPECT_TRUE(sd["points"][0]["vs_optimum_s"].is_null());  // 84 kg does not finish
  EXPECT_NEAR(sd["points"][2]["vs_optimum_s"].get<double>(),
              s.sweep.points[2].race_time_s - s.sweep.optimal_race_time_s, 1e-12);
  const auto* solves = row_of(sr.tables[1], "solves");
  ASSERT_NE(solves, nullptr);
  EXPECT_EQ((*solves)[1], 3);

  api::MpcStepRequest step;
  step.race = bahrain();
  step.lap = 20;
  step.fuel_used_mj = plan_result().optimal.plan.laps[19].fuel_used_j * 1e-6;
  step.battery_mj = 2.0;
  const api::MpcStepResult m = api::compute_mpc_step(step);
  ASSERT_TRUE(m.update.solution.ok());
  const api::Report mr = api::mpc_step_report(m);
  const json& md = mr.document;
  const auto* fuel = row_of(mr.tables[0], "fuel_mj (ΔE_f)");
  ASSERT_NE(fuel, nullptr);
  EXPECT_EQ((*fuel)[1], md["targets"]["fuel_mj"]);
  EXPECT_EQ((*fuel)[1].get<double>(), m.update.allocation.fuel_j * 1e-6);
  const auto* remaining = row_of(mr.tables[0], "remaining_race_time_s (map)");
  ASSERT_NE(remaining, nullptr);
  EXPECT_EQ((*remaining)[1], md["plan"]["race_time_s"]);
  const api::Table& plan = mr.tables[1];
  ASSERT_EQ(plan.rows.size(), 38u);  // laps 20..57
  for (std::size_t i = 0; i < plan.rows.size(); ++i)
    EXPECT_EQ(plan.rows[i][column(plan, "fuel_mj")], md["plan"]["laps"][i]["fuel_mj"]);
}

}  // namespace
}  // namespace pitwall::race_api_test
