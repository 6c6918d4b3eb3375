// Race laps are track data: a track file's "race_laps" (data/tracks/bahrain.json: 57), else the
// racing line's of the track's name (engine/track/race_laps.hpp); bad values are errors naming
// the field and the limit.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "api/track_io.hpp"
#include "api/track_json.hpp"
#include "engine/model/error.hpp"
#include "engine/track/race_laps.hpp"

namespace pitwall {
namespace {

using nlohmann::json;

json small_track() {
  return json{{"name", "oval"},
              {"segments",
               {{{"kind", "straight"}, {"length_m", 500.0}},
                {{"kind", "arc"}, {"length_m", 314.159}, {"radius_m", 100.0}, {"turn", "left"}},
                {{"kind", "straight"}, {"length_m", 500.0}},
                {{"kind", "arc"}, {"length_m", 314.159}, {"radius_m", 100.0}, {"turn", "left"}}}}};
}

TEST(RaceLaps, BuiltInTracksCarryTheirRaceLaps) {
  EXPECT_EQ(api::resolve_track("bahrain", 5.0, "track").race_laps, 57);
  EXPECT_EQ(api::resolve_track("spa", 5.0, "track").race_laps, 44);
  EXPECT_EQ(api::track_race_laps("bahrain", "track"), 57);
  EXPECT_EQ(api::race_laps_of("bahrain"), 57);
  EXPECT_EQ(api::race_laps_of("spa"), 44);
}

TEST(RaceLaps, RacingLinesByTheirFileName) {
  EXPECT_EQ(api::race_laps_of("Sakhir"), 57);
  EXPECT_EQ(api::race_laps_of("MONZA"), 53);
  EXPECT_EQ(api::race_laps_of("Spa-Francorchamps"), 44);
  EXPECT_FALSE(api::race_laps_of("Unlisted").has_value());
  const engine::track::RaceLaps* noris = engine::track::racing_line_race_laps("norisring");
  ASSERT_NE(noris, nullptr);
  EXPECT_EQ(noris->basis, engine::track::RaceLapsBasis::kRaceDistance);
  EXPECT_STREQ(engine::track::race_laps_basis_name(noris->basis), "305 km rule");
}

TEST(RaceLaps, ReadWrittenAndCheckedInTrackFiles) {
  json doc = small_track();
  EXPECT_EQ(api::segments_from_json(doc, "t.json").race_laps, 0);  // unknown
  doc["race_laps"] = 120;
  const auto d = api::segments_from_json(doc, "t.json");
  EXPECT_EQ(d.race_laps, 120);
  EXPECT_EQ(api::segments_from_json(json::parse(api::to_json_text(d)), "t.json").race_laps, 120);
  for (const json& bad : {json(0), json(12.5), json(201), json("57")}) {
    doc["race_laps"] = bad;
    try {
      api::segments_from_json(doc, "t.json");
      ADD_FAILURE() << "accepted race_laps " << bad.dump();
    } catch (const engine::InputError& e) {
      EXPECT_NE(e.problems().front().field.find("race_laps"), std::string::npos) << bad.dump();
    }
  }
}

}  // namespace
}  // namespace pitwall
