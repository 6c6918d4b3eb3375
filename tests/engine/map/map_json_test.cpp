// api/map_json: the fitted map as a JSON document round-trips bit-identically; loading is strict.
#include <gtest/gtest.h>

#include "api/map_json.hpp"
#include "engine/map/rng.hpp"
#include "engine/model/error.hpp"
#include "fit_support.hpp"

namespace pitwall {
namespace {

using engine::InputError;
using nlohmann::json;

json fitted_doc() {
  return api::map_to_json(engine::test::noisy_fit().map, {{"grid", "test"}, {"hash", "abc"}});
}

std::string error_field(const json& doc) {
  try {
    api::map_from_json(doc, "map.json");
  } catch (const InputError& e) {
    return e.problems().front().field;
  }
  return "(no error)";
}

TEST(MapJson, RoundTripEvaluatesIdentically) {
  const engine::LapTimeMap& map = engine::test::noisy_fit().map;
  const std::string text = fitted_doc().dump();
  const api::MapDocument back = api::map_from_json(json::parse(text), "map.json");
  EXPECT_EQ(back.provenance, (json{{"grid", "test"}, {"hash", "abc"}}));
  engine::FitRng rng(4);
  for (int k = 0; k < 50; ++k) {
    const engine::MapInput in{rng.uniform(0.8, 1.1) * 75e6, rng.uniform(-2e6, 2e6),
                              rng.uniform(700, 800), rng.uniform(0.0, 4e6)};
    const engine::MapEval a = engine::evaluate_map(map, in);
    const engine::MapEval b = engine::evaluate_map(back.map, in);
    EXPECT_EQ(a.lap_time_s, b.lap_time_s);
    EXPECT_EQ(a.total.gradient, b.total.gradient);
    EXPECT_EQ(a.total.hessian, b.total.hessian);
    EXPECT_EQ(a.lower.value, b.lower.value);
  }
  EXPECT_EQ(back.map.metrics.rmse_full_s, map.metrics.rmse_full_s);
  EXPECT_EQ(back.map.counts.nominal_total, map.counts.nominal_total);
  EXPECT_EQ(back.map.fit_options.seed, map.fit_options.seed);
  EXPECT_EQ(api::map_to_json(back.map, back.provenance).dump(), text);  // a fixed point
}

// Maps fitted before 2026-12-21 have no far-rising cap, no local battery threshold and none of
// their counts: they read back as what they were fitted with (no cap, whole-map RMSE), so a
// refit of their points reproduces them.
TEST(MapJson, MapsFittedBeforeTheFarRisingCapReadAsFittedWithout) {
  json doc = fitted_doc();
  ASSERT_EQ(doc["fit"]["nominal"]["branches"]["far_rising_cap_s"], 3.0);
  ASSERT_EQ(doc["fit"]["battery"]["affected_rmse_local"], true);
  doc["fit"]["nominal"]["branches"].erase("far_rising_cap_s");
  doc["fit"]["battery"].erase("affected_rmse_local");
  doc["metrics"].erase("far_rising_min_margin_s");
  doc["points"].erase("nominal_far_rising");
  const api::MapDocument old = api::map_from_json(doc, "map.json");
  EXPECT_EQ(old.map.fit_options.nominal.branches.far_rising_cap_s, 0.0);
  EXPECT_FALSE(old.map.fit_options.battery.affected_rmse_local);
  EXPECT_EQ(old.map.metrics.far_rising_min_margin_s, 0.0);
  EXPECT_EQ(old.map.counts.nominal_far_rising, 0u);
  doc["fit"]["nominal"]["branches"]["far_rising_cap_s"] = -1.0;
  EXPECT_THROW(engine::fit_lap_time_map(engine::test::noisy_points(),
                                        api::map_from_json(doc, "map.json").map.fit_options),
               InputError);
}

// The gradient options round-trip; a map without the field was fitted on lap times only and
// reads back with weight 0, so a refit of its points reproduces it.
TEST(MapJson, MapsFittedBeforeGradientsReadAsFittedOnLapTimes) {
  json doc = fitted_doc();
  ASSERT_TRUE(doc["fit"]["nominal"].contains("gradient"));
  doc["fit"]["nominal"]["gradient"]["weight"] = 0.25;
  doc["fit"]["nominal"]["gradient"]["rising_branch"] = true;
  const auto read = api::map_from_json(doc, "map.json").map.fit_options.nominal.gradient;
  EXPECT_EQ(read.weight, 0.25);
  EXPECT_TRUE(read.rising_branch);
  doc["fit"]["nominal"].erase("gradient");
  EXPECT_EQ(api::map_from_json(doc, "map.json").map.fit_options.nominal.gradient.weight, 0.0);
  doc = fitted_doc();
  doc["fit"]["nominal"]["gradient"]["scale"] = 1.0;
  EXPECT_EQ(error_field(doc), "map.json.fit.nominal.gradient.scale");
}

TEST(MapJson, MissingFieldIsNamed) {
  json doc = fitted_doc();
  doc["nominal"]["n2"].erase("b2");
  EXPECT_EQ(error_field(doc), "map.json.nominal.n2.b2");
}

TEST(MapJson, UnknownFieldIsNamed) {
  json doc = fitted_doc();
  doc["metrics"]["rmse_s"] = 1.0;
  EXPECT_EQ(error_field(doc), "map.json.metrics.rmse_s");
  doc = fitted_doc();
  doc["extra"] = 1;
  EXPECT_EQ(error_field(doc), "map.json.extra");
}

TEST(MapJson, ShapeAndTypeErrorsAreNamed) {
  json doc = fitted_doc();
  doc["nominal"]["n1"]["w1"][3].erase(0);
  EXPECT_EQ(error_field(doc), "map.json.nominal.n1.w1[3]");
  doc = fitted_doc();
  doc["battery"]["upper"]["kappa_s_per_j"] = "fast";
  EXPECT_EQ(error_field(doc), "map.json.battery.upper.kappa_s_per_j");
  doc = fitted_doc();
  doc["format_version"] = 2;
  EXPECT_EQ(error_field(doc), "map.json.format_version");
  doc = fitted_doc();
  doc["nominal"]["n1"]["input_scale"][0] = -1.0;
  EXPECT_EQ(error_field(doc), "map.json.nominal.n1");
  doc = fitted_doc();
  doc["provenance"] = "none";
  EXPECT_EQ(error_field(doc), "map.json.provenance");
}

}  // namespace
}  // namespace pitwall
