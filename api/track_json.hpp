#pragma once
// Segment descriptions (engine/track/segments.hpp) <-> JSON, and reading track files.
//
// The JSON is strict: a missing or unknown field, a value of the wrong type or outside its range
// is an engine::InputError naming "<source>: <JSON path>" (e.g. "spa.json: segments[12].radius_m").
// Format (docs/tracks.md):
//   { "name": "spa", "length_m": 6938.3, "pit_entry_m": 6813, "pit_exit_m": 490,
//     "derived_from": { "line_file": ..., "line_length_m": ..., "step_m": ..., ... },
//     "segments": [ {"kind": "straight", "length_m": 120.5},
//                   {"kind": "arc", "length_m": 40.0, "radius_m": 95.25, "turn": "right"},
//                   {"kind": "clothoid", "length_m": 30.0, "curvature_start_per_m": 0,
//                    "curvature_end_per_m": -0.0105}, ... ] }
// "race_laps": 57 gives the circuit's race laps (the race setup's laps range), the N of the nominal
// allocation and of a race; without it a track's race laps are unknown.
// length_m, the pit fields, race_laps, derived_from and each segment's slope_rad (default 0) are
// optional.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/track/raceline.hpp"
#include "engine/track/segments.hpp"

namespace pitwall::api {

engine::track::SegmentDescription segments_from_json(const nlohmann::json& doc,
                                                     const std::string& source);
nlohmann::json to_json(const engine::track::SegmentDescription& description);

// The JSON text as committed in data/tracks/: top-level fields one per line, one segment per
// line, so that a re-derivation diffs line by line.
std::string to_json_text(const engine::track::SegmentDescription& description);

// Reads and validates files. `field` names the input in errors when the file cannot be read
// (e.g. "--track"); problems inside the file are named by its path.
engine::track::Raceline read_line_file(const std::filesystem::path& path, const std::string& field);
engine::track::SegmentDescription read_segment_file(const std::filesystem::path& path,
                                                    const std::string& field);

// Writes text to a file, replacing it; InputError naming `field` when that fails.
void write_text_file(const std::filesystem::path& path, const std::string& text,
                     const std::string& field);

}  // namespace pitwall::api
