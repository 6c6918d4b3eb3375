#pragma once
// Tracks as users name them: a built-in (data/tracks/NAME.json, a segment description), a
// segment-description JSON file, or a public racing-line CSV file.
#include <optional>
#include <string>
#include <vector>

#include "engine/model/track.hpp"
#include "engine/track/race_laps.hpp"

namespace pitwall::api {

// Resolves `name_or_path` and samples it at `step_m`. `field` names the input in errors (e.g.
// "--track"). Throws engine::InputError for unknown names and for bad files. The track's
// race_laps are its file's "race_laps", else those of the racing line of its name (a line's
// file stem, engine/track/race_laps.hpp), else 0 (unknown).
engine::Track resolve_track(const std::string& name_or_path, double step_m,
                            const std::string& field);

// The race laps resolve_track gives the track, without sampling it; nullopt when unknown. Throws
// as resolve_track for unknown names and bad files.
std::optional<int> track_race_laps(const std::string& name_or_path, const std::string& field);

// The race laps of a track by its name: a built-in track's file, else the racing line of that
// name (case-insensitive); nullopt when neither knows them.
std::optional<int> race_laps_of(const std::string& track_name);

// The racing lines' race laps (engine/track/race_laps.hpp), as the lines report lists them.
using KnownRaceLaps = engine::track::RaceLaps;
using engine::track::kRaceDistanceM;
using engine::track::RaceLapsBasis;
inline const std::vector<KnownRaceLaps>& known_race_laps() {
  return engine::track::racing_line_race_laps();
}
inline const KnownRaceLaps* race_laps_entry(const std::string& line_name) {
  return engine::track::racing_line_race_laps(line_name);
}
using engine::track::race_laps_basis_name;

}  // namespace pitwall::api
