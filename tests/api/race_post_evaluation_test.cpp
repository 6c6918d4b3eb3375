// Post-evaluation (api/post_evaluation.hpp): the laps of a plan re-solved in worker processes
// (the real `pitwall worker`) equal the same laps solved one by one in this process.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "api/post_evaluation.hpp"
#include "engine/lap/lap_solver.hpp"
#include "tests/engine/lap/lap_fixtures.hpp"

namespace pitwall::api {
namespace {

using engine::LapKind;

// A short oval with a pit lane (15 s laps, ~6 MJ of fuel at full flow), so a lap solve takes
// about 0.1 s.
engine::LapProblem setup(engine::PitVariant pit) {
  engine::LapProblem p = lap_fixtures::nominal_problem(lap_fixtures::oval_track(150.0, 40.0, 10.0));
  p.variant.battery_path_bounds = true;
  p.variant.pit = pit;
  return p;
}

PostEvalRequest three_laps() {
  PostEvalRequest req;
  req.setups[LapKind::kNormal] = setup(engine::PitVariant::kNone);
  req.setups[LapKind::kInLap] = setup(engine::PitVariant::kInLap);
  req.worker_command = {PITWALL_CLI_PATH, "worker"};
  req.workers = 2;
  // Two plans sharing the tags 0 and 1; lap 2 of plan 0 is an in-lap.
  auto lap = [&](std::size_t plan, int n, LapKind kind, double fuel_mj, double battery_mj,
                 double mass_kg, double init_mj) {
    PostEvalLap l;
    l.plan = plan;
    l.lap = n;
    l.kind = kind;
    l.input = {fuel_mj * 1e6, battery_mj * 1e6, mass_kg, init_mj * 1e6};
    l.map_lap_time_s = 15.0;
    req.laps.push_back(l);
  };
  lap(0, 1, LapKind::kNormal, 4.6, -0.10, 820.0, 2.00);
  lap(0, 2, LapKind::kInLap, 4.0, 0.05, 819.9, 1.90);
  lap(0, 3, LapKind::kNormal, 4.5, -0.05, 819.8, 1.95);
  lap(1, 1, LapKind::kNormal, 4.4, -0.02, 820.0, 2.00);
  lap(1, 2, LapKind::kNormal, 4.4, -0.02, 819.9, 1.98);
  return req;
}

TEST(PostEvaluation, EqualsIndividualLapSolves) {
  PostEvalRequest req = three_laps();
  // Progress: once per lap answered, counting up to all of them, the ETA 0 at the end.
  std::vector<PostEvalProgress> reports;
  req.progress = [&](const PostEvalProgress& p) { reports.push_back(p); };
  const PostEvaluation res = post_evaluate(req);
  ASSERT_EQ(reports.size(), req.laps.size());
  for (std::size_t k = 0; k < reports.size(); ++k) {
    EXPECT_EQ(reports[k].done, k + 1);
    EXPECT_EQ(reports[k].total, req.laps.size());
    EXPECT_GE(reports[k].eta_s, 0.0);
  }
  EXPECT_EQ(reports.back().eta_s, 0.0);
  ASSERT_EQ(res.laps.size(), req.laps.size());
  EXPECT_EQ(res.failed, 0u);
  EXPECT_GE(res.chains, 3u);  // (plan 0, normal), (plan 0, in-lap), (plan 1, normal)
  for (std::size_t i = 0; i < req.laps.size(); ++i) {
    const auto& l = req.laps[i];
    engine::LapProblem p = req.setups.at(l.kind);
    p.fuel_j = l.input.fuel_j;
    p.battery_delta_j = l.input.battery_delta_j;
    p.mass_kg = l.input.mass_kg;
    p.battery_init_j = l.input.battery_init_j;
    const engine::LapSolution alone = engine::solve_lap(p, req.options);
    ASSERT_TRUE(alone.converged()) << "lap " << i << ": " << alone.reason;
    ASSERT_TRUE(res.laps[i].ok()) << "lap " << i << ": " << res.laps[i].status << " "
                                  << res.laps[i].reason;
    // Warm-started along the chain in a worker or cold here: the same optimum.
    EXPECT_NEAR(res.laps[i].lap_time_s, alone.lap_time_s, 1e-5) << "lap " << i;
    EXPECT_NEAR(res.laps[i].error_s, l.map_lap_time_s - alone.lap_time_s, 1e-5) << "lap " << i;
  }
  // The in-lap drives the pit lane at the speed limit: slower than the normal laps.
  EXPECT_GT(res.laps[1].lap_time_s, res.laps[0].lap_time_s + 0.5);

  const PostEvalSummary s0 = summarize_post_evaluation(req, res, 0);
  EXPECT_EQ(s0.laps, 3u);
  EXPECT_NEAR(s0.race_time_s,
              res.laps[0].lap_time_s + res.laps[1].lap_time_s + res.laps[2].lap_time_s, 1e-9);
  EXPECT_NEAR(s0.map_race_time_s, 45.0, 1e-12);
  const auto doc = post_evaluation_json(req, res, 1);
  EXPECT_EQ(doc["laps"].size(), 2u);
  EXPECT_EQ(doc["laps"][0]["status"], res.laps[3].status);
}

TEST(PostEvaluation, AFailedLapIsReportedAndTheOthersStillSolve) {
  PostEvalRequest req = three_laps();
  req.laps[1].kind = LapKind::kNormal;
  // Ends the lap above the battery window (40)-(41): infeasible.
  req.laps[1].input.battery_init_j = 3.5e6;
  req.laps[1].input.battery_delta_j = 1.0e6;
  const PostEvaluation res = post_evaluate(req);
  EXPECT_EQ(res.laps[1].status, "infeasible") << res.laps[1].reason;
  EXPECT_TRUE(std::isnan(res.laps[1].lap_time_s));
  EXPECT_EQ(res.failed, 1u);
  EXPECT_TRUE(res.laps[0].ok() && res.laps[2].ok());
  EXPECT_TRUE(std::isnan(summarize_post_evaluation(req, res, 0).race_time_s));
}

TEST(PostEvaluation, RoundOffAtTheBatteryWindowsEdgeIsNotInfeasible) {
  PostEvalRequest req = three_laps();
  req.laps.resize(2);
  // A plan that empties the battery ends a lap at -1e-7 J, not 0: within round-off.
  req.laps[0].input.battery_init_j = 0.3e6;
  req.laps[0].input.battery_delta_j = -0.3e6 - 1e-7;
  // 10 kJ below the window is not round-off: the lap solver refuses it (40)-(41).
  req.laps[1].kind = LapKind::kNormal;
  req.laps[1].input.battery_init_j = 0.3e6;
  req.laps[1].input.battery_delta_j = -0.31e6;
  const PostEvaluation res = post_evaluate(req);
  EXPECT_TRUE(res.laps[0].ok()) << res.laps[0].status << ": " << res.laps[0].reason;
  EXPECT_EQ(res.laps[1].status, "infeasible") << res.laps[1].reason;
}

TEST(PostEvaluation, AWorkerThatDiesFailsItsLapsWithTheReason) {
  PostEvalRequest req = three_laps();
  req.worker_command = {"/bin/false"};
  const PostEvaluation res = post_evaluate(req);
  EXPECT_EQ(res.failed, req.laps.size());
  for (const auto& r : res.laps) {
    EXPECT_EQ(r.status, "worker_failure");
    EXPECT_FALSE(r.reason.empty());
  }
}

TEST(PostEvaluation, ALapKindWithoutSetupIsBadInput) {
  PostEvalRequest req = three_laps();
  req.laps[0].kind = LapKind::kOutLap;
  try {
    post_evaluate(req);
    FAIL() << "no error";
  } catch (const engine::InputError& e) {
    EXPECT_EQ(e.problems().front().field, "post_evaluation.laps[0].kind");
  }
}

}  // namespace
}  // namespace pitwall::api
