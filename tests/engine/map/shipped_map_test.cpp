// The shipped default map: a test loads it and checks that its recorded metrics reproduce on
// its stored points. data/maps holds a map for the built-in Bahrain track, the
// default car and regulations and the default grid, found by its inputs exactly as
// `pitwall map show --track bahrain` finds it; its metrics and point counts reproduce on the
// .points.csv beside it, and its provenance hashes are those of the built-in inputs. A missing
// or stale shipped map FAILS these tests (it is built by the command in docs/maps.md).
//
// The checks themselves are tested on a map fitted by api::fit_map from synthetic points
// stored in a build database, so that they are known to pass on a genuine artifact and to
// fail on a tampered one.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "api/content_hash.hpp"
#include "api/data_dir.hpp"
#include "api/map_build.hpp"
#include "api/map_grid.hpp"
#include "api/map_use_cases.hpp"
#include "api/race_use_cases.hpp"
#include "engine/map/map_fit.hpp"
#include "engine/map/ripple.hpp"
#include "engine/map/synthetic.hpp"
#include "storage/map_build_store.hpp"
#include "tests/engine/map/scratch_dir.hpp"
#include "tests/engine/map/synthetic_build.hpp"
#include "tests/support/run_cli.hpp"

namespace pitwall {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kTolS = 1e-6;

// The inputs of the shipped default map: `pitwall map build --track bahrain` with every other
// flag at its default.
api::MapInputs shipped_inputs() {
  api::MapInputs in;
  in.track = "bahrain";
  return in;
}

// The shipped map, looked up by its inputs the way `map show --track bahrain` does. Fails the
// calling test (ASSERT) when there is none.
void find_shipped_map(api::StoredMap& out) {
  map_test::scratch_dir();
  try {
    out = api::map_for_inputs(shipped_inputs());
  } catch (const engine::InputError& e) {
    FAIL() << "no shipped default map for Bahrain in " << (api::data_dir() / "maps")
           << " (or it is stale: its inputs no longer hash to the current id): " << e.what();
  }
  ASSERT_EQ(fs::canonical(out.path.parent_path()), fs::canonical(api::data_dir() / "maps"))
      << out.path;
}

std::string near(const char* what, double recorded, double recomputed) {
  if (std::abs(recorded - recomputed) <= kTolS) return "";
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s: recorded %.9g, recomputed %.9g", what, recorded, recomputed);
  return buf;
}

// Every recorded metric and count that does not reproduce on the stored points (empty: all do).
std::vector<std::string> metric_mismatches(const api::StoredMap& m) {
  const auto& map = m.document.map;
  const auto points = api::read_map_points(m);
  const auto is_val = engine::map_validation_split(points, map.fit_options.validation_fraction,
                                                   map.fit_options.seed);
  const auto r = engine::map_metrics(map, points, is_val);
  const auto& s = map.metrics;
  std::vector<std::string> out;
  for (const auto& e :
       {near("rmse_nominal_s", s.rmse_nominal_s, r.rmse_nominal_s),
        near("rmse_full_s", s.rmse_full_s, r.rmse_full_s),
        near("rmse_battery_s", s.rmse_battery_s, r.rmse_battery_s),
        near("max_abs_nominal_s", s.max_abs_nominal_s, r.max_abs_nominal_s),
        near("max_abs_full_s", s.max_abs_full_s, r.max_abs_full_s),
        near("train_rmse_nominal_s", s.train_rmse_nominal_s, r.train_rmse_nominal_s),
        near("mean_lap_time_s", s.mean_lap_time_s, r.mean_lap_time_s),
        near("battery_conservative_fraction", s.battery_conservative_fraction,
             r.battery_conservative_fraction),
        near("far_rising_min_margin_s", s.far_rising_min_margin_s, r.far_rising_min_margin_s)}) {
    if (!e.empty()) out.push_back(e);
  }
  std::size_t nominal = 0, battery = 0, excluded = 0, nominal_val = 0, battery_val = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    if (!p.ok) {
      ++excluded;
      continue;
    }
    (p.nominal ? nominal : battery) += 1;
    if (is_val[i]) (p.nominal ? nominal_val : battery_val) += 1;
  }
  auto count = [&](const char* what, std::size_t recorded, std::size_t recomputed) {
    if (recorded != recomputed) {
      out.push_back(std::string(what) + ": recorded " + std::to_string(recorded) +
                    ", in the points file " + std::to_string(recomputed));
    }
  };
  const auto& c = map.counts;
  count("points.nominal_total", c.nominal_total, nominal);
  count("points.battery_total", c.battery_total, battery);
  count("points.excluded", c.excluded, excluded);
  count("points.nominal_validation", c.nominal_validation, nominal_val);
  count("points.battery_validation", c.battery_validation, battery_val);
  const auto& prov = m.document.provenance;
  if (!prov.contains("data_points") || !prov["data_points"].contains("total")) {
    out.push_back("provenance.data_points.total is missing");
  } else {
    count("provenance.data_points.total", prov["data_points"]["total"].get<std::size_t>(),
          points.size());
    count("provenance.data_points.failed", prov["data_points"].value("failed", std::size_t{0}),
          excluded);
  }
  return out;
}

// Every provenance entry that is not that of `inputs` resolved now (empty: all match).
std::vector<std::string> provenance_mismatches(const api::StoredMap& m,
                                               const api::MapInputs& inputs) {
  const auto in = api::resolve_map_inputs(inputs);
  const auto& setup = in.inputs.at("setup");
  const json& prov = m.document.provenance;
  std::vector<std::string> out;
  auto expect = [&](const std::string& key, const std::string& name, const std::string& hash) {
    if (!prov.contains(key) || !prov[key].is_object()) {
      out.push_back("provenance." + key + " is missing");
      return;
    }
    if (prov[key].value("name", "") != name)
      out.push_back("provenance." + key + ".name is " + prov[key].value("name", "") + ", not " +
                    name);
    if (prov[key].value("hash", "") != hash)
      out.push_back("provenance." + key + ".hash is " + prov[key].value("hash", "") +
                    ", the built-in's is " + hash);
  };
  expect("track", inputs.track, api::content_hash(setup.at("track")));
  expect("car", inputs.car, api::content_hash(setup.at("car")));
  expect("regulations", inputs.regulations, api::content_hash(setup.at("regulations")));
  expect("grid", in.grid.name, api::content_hash(in.grid.spec));
  if (prov.value("map_id", "") != in.id) out.push_back("provenance.map_id is not the inputs' id");
  if (m.id != in.id) out.push_back("the map's id is not the inputs' id");
  if (prov.value("variant", "") != inputs.variant) out.push_back("provenance.variant differs");
  if (prov.value("solver_options_hash", "") != api::content_hash(in.inputs.at("options")))
    out.push_back("provenance.solver_options_hash differs from the current lap options");
  // The solver revision that solved the points is recorded; that it differs from this build's
  // is no mismatch (any edit of the solver's sources changes it): re-solving the points
  // decides whether they are stale (shipped_map_resolve_test.cpp).
  if (!prov.contains("solver") || !prov["solver"].is_string() ||
      prov["solver"].get<std::string>().empty())
    out.push_back("provenance.solver (the lap solver revision of the build) is missing");
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& e : v) s += "\n  " + e;
  return s;
}

TEST(ShippedMap, BahrainDefaultIsInDataMapsAndShownByMapShow) {
  api::StoredMap m;
  ASSERT_NO_FATAL_FAILURE(find_shipped_map(m));
  // The CLI finds the same file.
  const auto r = testing::run_cli("map show --track bahrain --format json");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string& text = r.out;
  const auto doc = json::parse(text);
  EXPECT_EQ(doc.at("map_id"), m.id);
  EXPECT_EQ(fs::canonical(doc.at("file").get<std::string>()), fs::canonical(m.path));
}

TEST(ShippedMap, RecordedMetricsReproduceOnItsStoredPoints) {
  api::StoredMap m;
  ASSERT_NO_FATAL_FAILURE(find_shipped_map(m));
  const auto bad = metric_mismatches(m);
  EXPECT_TRUE(bad.empty()) << m.path << joined(bad);
  // Fitted on the whole default grid (2002 nominal points), with battery-limit data.
  EXPECT_GT(m.document.map.counts.nominal_total, 1000u);
  EXPECT_GT(m.document.map.counts.battery_total, 0u);
}

// §V's ripple check holds for the shipped map on its own data: on every line of constant
// (ΔE_b, m) through 95-105 % of the nominal ΔE_f, no local minimum the data does not have.
TEST(ShippedMap, HasNoRippleItsDataDoesNotHave) {
  api::StoredMap m;
  ASSERT_NO_FATAL_FAILURE(find_shipped_map(m));
  engine::RippleCheckOptions ro;
  ro.nominal_fuel_j = api::resolve_grid("default", "grid").nominal_fuel_j;
  const auto r = engine::check_ripples(m.document.map, api::read_map_points(m), ro);
  EXPECT_GT(r.lines_checked, 50u);
  EXPECT_TRUE(r.ok()) << r.unexplained << " false minima, deepest " << r.max_unexplained_depth_s
                      << " s";
}

// How the fit gets there (engine::fit_lap_time_map with a ripple check): on the shipped map's
// points, a nominal fit with false minima is replaced by one from another initialisation that
// has none; a fit without any is kept as it is.
TEST(ShippedMap, TheRippleCheckedFitHasNoFalseMinimum) {
  api::StoredMap m;
  ASSERT_NO_FATAL_FAILURE(find_shipped_map(m));
  const auto points = api::read_map_points(m);
  engine::RippleCheckOptions ro;
  ro.nominal_fuel_j = api::resolve_grid("default", "grid").nominal_fuel_j;
  const engine::MapFitOptions options;
  const auto plain = engine::fit_lap_time_map(points, options);
  const auto plain_ripples = engine::check_ripples(plain.map, points, ro);
  const auto checked = engine::fit_lap_time_map(points, options, ro, api::kNominalFitAttempts);
  ASSERT_TRUE(checked.report.ripple.has_value());
  EXPECT_TRUE(checked.report.ripple->ok());
  if (plain_ripples.ok()) {
    EXPECT_EQ(checked.report.nominal_attempts, 1);
    EXPECT_EQ(checked.map.metrics.rmse_nominal_s, plain.map.metrics.rmse_nominal_s);
  } else {
    EXPECT_GT(checked.report.nominal_attempts, 1);
  }
  // The shipped artifact is that fit.
  EXPECT_NEAR(checked.map.metrics.rmse_nominal_s, m.document.map.metrics.rmse_nominal_s, kTolS);
}

TEST(ShippedMap, ProvenanceIsTheBuiltInTrackCarAndRegulations) {
  api::StoredMap m;
  ASSERT_NO_FATAL_FAILURE(find_shipped_map(m));
  const auto bad = provenance_mismatches(m, shipped_inputs());
  EXPECT_TRUE(bad.empty()) << m.path << joined(bad);
}

// The 2026 map (f1-2026 car and rules, their grid f1-2026): found by its inputs, its metrics
// reproduce on its points, its provenance is the built-in inputs. Its battery correction needed
// the network form (the paper's form misses the data by 0.063 s rms, docs/maps.md), and with it
// both RMSEs lie within twice the 2021 map's.
TEST(ShippedMap, Bahrain2026IsConsistentAndWithinTwiceThe2021Errors) {
  api::MapInputs inputs = shipped_inputs();
  inputs.car = "f1-2026";
  inputs.regulations = "f1-2026";
  map_test::scratch_dir();
  api::StoredMap m;
  try {
    m = api::map_for_inputs(inputs);
  } catch (const engine::InputError& e) {
    FAIL() << "no shipped 2026 map for Bahrain: " << e.what();
  }
  EXPECT_EQ(api::grid_of(inputs), "f1-2026");
  const auto bad = metric_mismatches(m);
  EXPECT_TRUE(bad.empty()) << m.path << joined(bad);
  const auto wrong = provenance_mismatches(m, inputs);
  EXPECT_TRUE(wrong.empty()) << m.path << joined(wrong);
  const auto& map = m.document.map;
  ASSERT_TRUE(map.upper.enabled);
  EXPECT_EQ(map.upper.zeta.inputs(), engine::kZetaNetworkInputs);
  api::StoredMap m2021;
  ASSERT_NO_FATAL_FAILURE(find_shipped_map(m2021));
  EXPECT_LE(map.metrics.rmse_nominal_s, 2.0 * m2021.document.map.metrics.rmse_nominal_s);
  EXPECT_LE(map.metrics.rmse_battery_s, 2.0 * m2021.document.map.metrics.rmse_battery_s);
  EXPECT_LE(map.metrics.rmse_full_s, 2.0 * m2021.document.map.metrics.rmse_full_s);
}

// Spa, the second built-in track, ships its maps for the default car and rules: each variant
// is found by its inputs alone, its metrics reproduce on its points, its provenance is the
// built-in inputs; a 44-lap race with a stop plans on them out of the box.
TEST(ShippedMap, SpaMapsAreConsistentAndAPlanNeedsNoBuild) {
  map_test::scratch_dir();
  for (const char* variant : {"nominal", "in-lap", "out-lap"}) {
    SCOPED_TRACE(variant);
    api::MapInputs inputs = shipped_inputs();
    inputs.track = "spa";
    inputs.variant = variant;
    api::StoredMap m;
    try {
      m = api::map_for_inputs(inputs);
    } catch (const engine::InputError& e) {
      FAIL() << "no shipped Spa map: " << e.what();
    }
    const auto bad = metric_mismatches(m);
    EXPECT_TRUE(bad.empty()) << m.path << joined(bad);
    const auto wrong = provenance_mismatches(m, inputs);
    EXPECT_TRUE(wrong.empty()) << m.path << joined(wrong);
  }
  api::PlanRequest req;
  req.race.track = "spa";
  req.race.laps = 44;
  req.pit_laps = {22};
  const json d = api::plan_race(req).document;
  ASSERT_TRUE(d["optimal"]["ok"].get<bool>()) << d["optimal"]["reason"];
  EXPECT_LE(d["optimal"]["race_time_s"].get<double>(), d["heuristic"]["race_time_s"].get<double>());
  for (const char* kind : {"normal", "in_lap", "out_lap"})
    EXPECT_EQ(d["maps"][kind]["found_by"], "inputs") << kind;
}

// A 2026 race plan on the shipped 2026 maps (found by the inputs alone, with a pit stop): the
// store stays within its 4 MJ window at every lap's start and end, no lap moves more than the
// window, the heuristic is the 2026 one, and the optimal plan is not slower than it.
TEST(ShippedMap, A2026PlanKeepsTheStoreInItsWindowEveryLap) {
  map_test::scratch_dir();
  api::PlanRequest req;
  req.race.car = "f1-2026";
  req.race.regulations = "f1-2026";
  req.pit_laps = {20};
  const api::PlanResult r = api::compute_plan(req);
  ASSERT_TRUE(r.optimal.ok());
  EXPECT_EQ(r.heuristic_rule, engine::HeuristicRule::kHoldMidWindow);
  const double window_j = r.race.rules.battery_window_j;
  EXPECT_EQ(window_j, 4e6);
  for (const engine::RacePlan* plan : {&r.optimal.plan, &r.heuristic}) {
    ASSERT_EQ(plan->laps.size(), 57u);
    for (const auto& lap : plan->laps) {
      const double end_j = lap.battery_j + lap.battery_delta_j;
      EXPECT_GE(lap.battery_j, -1e-3) << "lap " << lap.lap;
      EXPECT_LE(lap.battery_j, window_j + 1e-3) << "lap " << lap.lap;
      EXPECT_GE(end_j, -1e-3) << "lap " << lap.lap;
      EXPECT_LE(end_j, window_j + 1e-3) << "lap " << lap.lap;
      EXPECT_LE(std::abs(lap.battery_delta_j), window_j + 1e-3) << "lap " << lap.lap;
      EXPECT_TRUE(lap.in_range) << "lap " << lap.lap;
    }
  }
  ASSERT_TRUE(r.comparison.has_value());
  EXPECT_GE(r.comparison->total_s, 0.0);
}

// Overtake laps in a 2026 race (an MPC simulation, announced at their first lap): they use the
// shipped overtake map, and the MPC finishes close to the non-causal plan that knew of them.
TEST(ShippedMap, A2026RaceWithOvertakeLapsUsesTheOvertakeMap) {
  map_test::scratch_dir();
  api::SimulateRequest req;
  req.race.car = "f1-2026";
  req.race.regulations = "f1-2026";
  engine::SimulationScenario sc;
  sc.pit_stops = {{10}, {35}};
  sc.overtakes = {{45, 46}};
  req.scenario = sc;
  const json d = api::simulate_mpc(req).document;
  ASSERT_TRUE(d["ok"].get<bool>()) << d["failure"];
  EXPECT_TRUE(d["completed"].get<bool>());
  EXPECT_EQ(d["scenario"]["overtakes"], json::parse(R"([{"first_lap": 45, "last_lap": 46}])"));
  EXPECT_EQ(d["maps"]["overtake"]["variant"], "overtake");
  for (const char* plan : {"mpc", "non_causal"}) {
    const json& laps = d[plan]["laps"];
    ASSERT_EQ(laps.size(), 57u) << plan;
    for (int lap = 1; lap <= 57; ++lap) {
      const char* want = lap == 45 || lap == 46   ? "overtake"
                         : lap == 10 || lap == 35 ? "in_lap"
                         : lap == 11 || lap == 36 ? "out_lap"
                                                  : "normal";
      EXPECT_EQ(laps[lap - 1]["kind"], want) << plan << " lap " << lap;
    }
  }
  const double gap_s = d["race_time_difference_s"].get<double>();
  EXPECT_GE(gap_s, -1e-6);
  EXPECT_LT(gap_s, 0.5);
}

// The checks above on a genuine artifact of api::fit_map (synthetic lap times on a small grid
// for the built-in Bahrain inputs, stored in a build database as `map build` stores them), and
// on tampered copies of it.
class ShippedMapChecks : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto dir = map_test::scratch_dir() / "synthetic";
    fs::create_directories(dir);
    std::ofstream(dir / "grid.json") << R"({"name": "check",
      "nominal": {"fuel_mj": [60, 66, 72, 76, 80, 82, 84, 86, 88, 90, 92, 94, 97, 100],
                  "battery_delta_mj": [-2, 0, 2], "mass_kg": [752, 807, 862]},
      "battery": {"fuel_mj": [83.83], "battery_delta_mj": [-2, 0, 2], "mass_kg": [807],
                  "battery_init_mj": [0, 0.5, 1, 1.5, 2, 2.5, 3, 3.5, 4]}})";
    inputs_ = shipped_inputs();
    inputs_.grid = (dir / "grid.json").string();
    const auto in = api::resolve_map_inputs(inputs_);
    map_test::store_synthetic_points(in, (dir / "build.db").string(), in.inputs.dump(), 5);
    api::MapFitRequest fit;
    fit.inputs = inputs_;
    fit.db_path = (dir / "build.db").string();
    fit.out_dir = (dir / "maps").string();
    fit.name = "bahrain-check";
    api::fit_map(fit);
    path_ = dir / "maps" / "bahrain-check.json";
  }

  static api::MapInputs inputs_;
  static fs::path path_;
};
api::MapInputs ShippedMapChecks::inputs_;
fs::path ShippedMapChecks::path_;

TEST_F(ShippedMapChecks, PassOnAFreshFit) {
  const auto m = api::resolve_map(path_.string(), "map");
  EXPECT_EQ(joined(metric_mismatches(m)), "");
  EXPECT_EQ(joined(provenance_mismatches(m, inputs_)), "");
  EXPECT_EQ(m.document.map.counts.excluded, 1u);
}

TEST_F(ShippedMapChecks, FailOnAChangedPointOrForeignInputs) {
  // One stored lap time 0.1 s off: if it is a validation point, the RMSE moves; if a training
  // point, the training RMSE does. Either way the metrics no longer reproduce. (Row 16: 66 MJ on
  // the second line, a fitted point; a far rising point is a bound, not in the metrics.)
  const auto copy = path_.parent_path() / "tampered.json";
  fs::copy_file(path_, copy, fs::copy_options::overwrite_existing);
  {
    std::ifstream in(path_.parent_path() / "bahrain-check.points.csv");
    std::ofstream out(path_.parent_path() / "tampered.points.csv");
    std::string line;
    for (int n = 0; std::getline(in, line); ++n) {
      if (n == 16) {  // lap_time_s is the sixth column
        std::size_t start = 0;
        for (int column = 0; column < 5; ++column) start = line.find(',', start) + 1;
        const auto end = line.find(',', start);
        const double t = std::stod(line.substr(start, end - start)) + 0.1;
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.17g", t);
        line = line.substr(0, start) + buf + line.substr(end);
      }
      out << line << "\n";
    }
  }
  const auto t = api::resolve_map(copy.string(), "map");
  EXPECT_FALSE(metric_mismatches(t).empty());
  // Another car: every hash that depends on it differs.
  auto other = inputs_;
  other.car = "f1-2021-public";
  const auto bad = provenance_mismatches(api::resolve_map(path_.string(), "map"), other);
  EXPECT_FALSE(bad.empty());
  EXPECT_NE(joined(bad).find("provenance.car.hash"), std::string::npos) << joined(bad);
}

}  // namespace
}  // namespace pitwall
