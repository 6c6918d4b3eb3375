// The race NLP's rows as constraint families (engine/race/race_families.hpp): per lap the
// balances (3), (7), (12) and one epigraph row (63)/(64) per piece of that lap's map; the row
// bounds and the Jacobian follow the families; a warm start carries the multipliers family by
// family and restarts the epigraph rows of a lap whose map changed.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "engine/race/race_families.hpp"
#include "engine/race/race_nlp.hpp"
#include "engine/race/race_solver.hpp"
#include "race_fixtures.hpp"

namespace pitwall::engine {
namespace {

using race::Family;

// Laps alternate between a map with one nominal piece and none of (64), and one with the kink
// (two nominal pieces) and a lower-battery correction.
RaceProblem mixed_problem(int laps) {
  auto plain = std::make_shared<test::QuadraticModel>();
  auto kinked = std::make_shared<test::QuadraticModel>();
  kinked->kink = true;
  kinked->lower_correction = true;
  RaceProblem p = test::quadratic_problem(plain, laps, laps * 1.7);
  for (int i = 1; i < laps; i += 2) p.laps[i].model = kinked;
  return p;
}

TEST(RaceFamilies, EachLapHasItsBalancesThenOneRowPerPieceOfItsMap) {
  const RaceProblem p = mixed_problem(5);
  const race::NlpSetup s = race::build_nlp_setup(p);
  const race::RaceLayout& l = s.layout;
  int row = 0;
  for (int i = 0; i < 5; ++i) {
    const bool kinked = i % 2 == 1;
    EXPECT_EQ(l.block_begin(i), row);
    EXPECT_EQ(l.row(Family::kFuelBalance, i), row);
    EXPECT_EQ(l.row(Family::kBatteryBalance, i), row + 1);
    EXPECT_EQ(l.row(Family::kMassBalance, i), row + 2);
    EXPECT_EQ(l.row(Family::kNominalEpigraph, i), row + 3);
    EXPECT_EQ(s.nominal_rows(i), kinked ? 2 : 1);
    EXPECT_EQ(s.correction_rows(i), kinked ? 1 : 0);
    row += 3 + s.nominal_rows(i) + s.correction_rows(i);
    EXPECT_EQ(l.block_end(i), row);
  }
  EXPECT_EQ(s.m, row);
  // Balances are equalities, epigraph rows g >= 0.
  for (int r = 0; r < s.m; ++r) {
    int lap = 0;
    const Family f = l.family_of_row(r, &lap);
    const bool epigraph = f == Family::kNominalEpigraph || f == Family::kCorrectionEpigraph;
    EXPECT_EQ(s.g_l[r], 0.0) << race::descriptor(f).name << " lap " << lap;
    EXPECT_EQ(s.g_u[r] > 1e19, epigraph) << race::descriptor(f).name << " lap " << lap;
  }
}

// Every Jacobian entry of a row is in its lap's variables (or the next lap's states), and an
// epigraph row has its own epigraph variable: T_nom for (63), ΔT_b for (64).
TEST(RaceFamilies, JacobianRowsBelongToTheirFamilyAndLap) {
  const RaceProblem p = mixed_problem(4);
  const race::NlpSetup s = race::build_nlp_setup(p);
  race::RaceNlp nlp(s);
  std::vector<int> rows(s.nnz_jac), cols(s.nnz_jac);
  nlp.jacobian_structure(rows.data(), cols.data());
  std::vector<int> epigraph_var(s.m, -1);
  for (int k = 0; k < s.nnz_jac; ++k) {
    int lap = 0;
    const Family f = s.layout.family_of_row(rows[k], &lap);
    ASSERT_GE(lap, 0);
    EXPECT_GE(cols[k], s.lap_var(lap, 0)) << race::descriptor(f).name;
    EXPECT_LT(cols[k], s.lap_var(lap + 1, 0) + 7) << race::descriptor(f).name;
    if (cols[k] == s.lap_var(lap, race::kNominal) || cols[k] == s.lap_var(lap, race::kCorrection))
      epigraph_var[rows[k]] = cols[k];
  }
  for (int r = 0; r < s.m; ++r) {
    int lap = 0;
    const Family f = s.layout.family_of_row(r, &lap);
    if (f == Family::kNominalEpigraph) {
      EXPECT_EQ(epigraph_var[r], s.lap_var(lap, race::kNominal));
    } else if (f == Family::kCorrectionEpigraph) {
      EXPECT_EQ(epigraph_var[r], s.lap_var(lap, race::kCorrection));
    }
  }
}

// A pit stop announced for lap 3 gives it another map: its balances keep their multipliers, its
// epigraph rows restart at T_nom's unit price; every other lap keeps all of its multipliers.
TEST(RaceFamilies, WarmStartRestartsTheEpigraphRowsOfALapWhoseMapChanged) {
  RaceProblem p = mixed_problem(6);
  const RaceSolution cold = solve_race(p);
  ASSERT_TRUE(cold.ok()) << cold.reason;
  const race::NlpSetup before = race::build_nlp_setup(p);
  p.laps[2].model = p.laps[1].model;  // lap 3: kinked map instead of the plain one
  race::NlpSetup s = race::build_nlp_setup(p);
  ASSERT_TRUE(race::apply_warm_start(s, cold.warm));
  const auto& w = cold.warm;
  for (int i = 0; i < 6; ++i) {
    for (Family f : {Family::kFuelBalance, Family::kBatteryBalance, Family::kMassBalance}) {
      const int k = before.layout.row(f, i) - before.layout.block_begin(i);
      EXPECT_EQ(s.lambda0[s.layout.row(f, i)], w.laps[i].lambda[k]) << "lap " << i;
    }
    for (Family f : {Family::kNominalEpigraph, Family::kCorrectionEpigraph})
      for (int k = 0; k < s.layout.count(f, i); ++k) {
        const double got = s.lambda0[s.layout.row(f, i, k)];
        if (i != 2) {
          const int j = before.layout.row(f, i, k) - before.layout.block_begin(i);
          EXPECT_EQ(got, w.laps[i].lambda[j]) << race::descriptor(f).name << " lap " << i;
        } else {
          EXPECT_EQ(got, f == Family::kNominalEpigraph ? -0.5 : 0.0) << race::descriptor(f).name;
        }
      }
  }
  // And the warm start finds the cold optimum of the new problem.
  const RaceSolution cold_new = solve_race(p);
  const RaceSolution warm_new = solve_race(p, {}, &cold.warm);
  ASSERT_TRUE(cold_new.ok() && warm_new.ok()) << warm_new.reason;
  EXPECT_NEAR(warm_new.plan.race_time_s, cold_new.plan.race_time_s, 1e-6);
}

}  // namespace
}  // namespace pitwall::engine
