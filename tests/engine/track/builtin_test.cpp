// The built-in tracks: they load, their lengths match the public racing lines, re-deriving them
// from the shared CSV files gives exactly the committed JSON, and their quasi-steady-state lap
// time is within 0.5 % of the full line's.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "api/car_io.hpp"
#include "api/data_dir.hpp"
#include "api/track_io.hpp"
#include "api/track_json.hpp"
#include "api/track_use_cases.hpp"
#include "engine/qss/qss.hpp"
#include "engine/track/raceline.hpp"
#include "engine/track/segments.hpp"
#include "tests/support/text.hpp"

namespace pitwall {
namespace {

using testing::read_file;

struct Builtin {
  const char* name;
  const char* line_file;
};
const Builtin kBuiltins[] = {{"bahrain", "Sakhir.csv"}, {"spa", "Spa.csv"}};

std::string shared_line(const char* file) {
  return std::string(PITWALL_SHARED_DIR) + "/tracks/racelines/" + file;
}

double public_line_length(const char* file) {
  const auto line = api::read_line_file(shared_line(file), "test");
  return engine::track::closed_arc_length(line.x_m, line.y_m).length_m;
}

TEST(BuiltinTracks, LoadAndMatchThePublicLineLengths) {
  for (const auto& b : kBuiltins) {
    const auto track = api::resolve_track(b.name, 5.0, "--track");
    const double line = public_line_length(b.line_file);
    EXPECT_NEAR(track.length_m / line, 1.0, 0.01) << b.name;  // the requirement: 1 %
    EXPECT_NEAR(track.length_m, line, 0.01) << b.name;        // what the fit gives: 1 cm
    EXPECT_NEAR(track.step_m, 5.0, 0.01);
    EXPECT_TRUE(track.has_pit_lane()) << b.name;
    EXPECT_LT(track.pit_exit_m, track.pit_entry_m);
    // Compact: tens of segments, not one per sample.
    const auto d = api::read_segment_file(api::builtin_file("tracks", b.name, "--track"), "t");
    EXPECT_GE(d.segments.size(), 20u) << b.name;
    EXPECT_LE(d.segments.size(), 200u) << b.name;
  }
}

TEST(BuiltinTracks, DerivationIsReproducible) {
  for (const auto& b : kBuiltins) {
    const auto file = api::builtin_file("tracks", b.name, "--track");
    const std::string committed = read_file(file);
    const auto d = api::read_segment_file(file, "t");
    ASSERT_TRUE(d.derived) << b.name;
    EXPECT_EQ(std::filesystem::path(d.derivation.line_file).filename(), b.line_file);
    const auto request = api::rederive_request(d, shared_line(b.line_file));
    const auto again = api::derive_description(request);
    EXPECT_EQ(api::to_json_text(again.description), committed) << b.name;
  }
}

// QSS lap on the built-in (segments) and on the full public line, same car and step.
TEST(BuiltinTracks, QssLapTimeWithinHalfAPercentOfTheFullLine) {
  const auto car = api::resolve_car("f1-2021-public", "--car");
  const auto rules = api::resolve_regulations("f1-2014-2021", "--rules");
  engine::QssOptions options;
  options.mass_kg = 807.0;
  for (const auto& b : kBuiltins) {
    const auto builtin = api::resolve_track(b.name, 5.0, "--track");
    const auto full = api::resolve_track(shared_line(b.line_file), 5.0, "--track");
    const double t_builtin = engine::simulate_qss(builtin, car, rules, options).lap_time_s;
    const double t_full = engine::simulate_qss(full, car, rules, options).lap_time_s;
    const double error = std::abs(t_builtin / t_full - 1.0);
    RecordProperty(std::string(b.name) + "_lap_time_builtin_s", std::to_string(t_builtin));
    RecordProperty(std::string(b.name) + "_lap_time_line_s", std::to_string(t_full));
    EXPECT_LT(error, 0.005) << b.name << ": built-in " << t_builtin << " s, line " << t_full
                            << " s";
    // Sanity: these are F1 laps (Bahrain ~1:30, Spa ~1:45 in 2021 qualifying).
    EXPECT_GT(t_full, 75.0);
    EXPECT_LT(t_full, 130.0);
    std::printf("%s: QSS lap built-in %.3f s, line %.3f s, difference %+.3f %%\n", b.name,
                t_builtin, t_full, 100.0 * (t_builtin / t_full - 1.0));
  }
}

}  // namespace
}  // namespace pitwall
