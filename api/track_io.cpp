#include "api/track_io.hpp"

#include <filesystem>

#include "api/data_dir.hpp"
#include "api/track_json.hpp"
#include "engine/track/line_track.hpp"
#include "engine/track/segments.hpp"

namespace pitwall::api {
namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::filesystem::path description_file(const std::string& name_or_path, const std::string& field) {
  return ends_with(name_or_path, ".json") ? std::filesystem::path(name_or_path)
                                          : builtin_file("tracks", name_or_path, field);
}

// A track file's own race laps, else the racing line's of the track's name.
int race_laps_or_line(int own, const std::string& name) {
  if (own > 0) return own;
  const KnownRaceLaps* line = race_laps_entry(name);
  return line != nullptr ? line->laps : 0;
}

}  // namespace

engine::Track resolve_track(const std::string& name_or_path, double step_m,
                            const std::string& field) {
  if (ends_with(name_or_path, ".csv")) {
    const auto line = read_line_file(name_or_path, field);
    engine::track::LineTrackOptions options;
    options.step_m = step_m;
    engine::Track track = engine::track::track_from_line(
        line, std::filesystem::path(name_or_path).stem().string(), options);
    track.race_laps = race_laps_or_line(0, track.name);
    return track;
  }
  const std::filesystem::path path = description_file(name_or_path, field);
  const auto description = read_segment_file(path, field);
  engine::Track track =
      engine::track::sample_segments(description, step_m, path.string(), "step_m");
  track.race_laps = race_laps_or_line(track.race_laps, track.name);
  return track;
}

std::optional<int> track_race_laps(const std::string& name_or_path, const std::string& field) {
  int laps = 0;
  if (ends_with(name_or_path, ".csv")) {
    // The line itself first: a file that is missing or not a racing line is the track's fault,
    // not a missing race distance's (the laps would be blamed for it).
    read_line_file(name_or_path, field);
    laps = race_laps_or_line(0, std::filesystem::path(name_or_path).stem().string());
  } else {
    const auto d = read_segment_file(description_file(name_or_path, field), field);
    laps = race_laps_or_line(d.race_laps, d.name);
  }
  if (laps > 0) return laps;
  return std::nullopt;
}

std::optional<int> race_laps_of(const std::string& track_name) {
  if (is_plain_name(track_name) &&
      std::filesystem::exists(data_dir() / "tracks" / (track_name + ".json"))) {
    return track_race_laps(track_name, "track");
  }
  if (const KnownRaceLaps* line = race_laps_entry(track_name)) return line->laps;
  return std::nullopt;
}

}  // namespace pitwall::api
