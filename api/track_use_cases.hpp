#pragma once
// Track use cases, shared by the CLI (`pitwall track import|show|derive`) and the service.
// Each returns a Report: a JSON document (keys carry units) plus the tables a person reads.
#include <string>

#include "api/report.hpp"
#include "engine/track/curvature.hpp"
#include "engine/track/segment_fit.hpp"
#include "engine/track/segments.hpp"

namespace pitwall::api {

// Import a racing-line CSV: validate it, sample it at step_m, summarise it, and optionally
// write the sampled track as CSV (s_m,curvature_per_m,slope_rad).
struct TrackImportRequest {
  std::string path;
  std::string name;  // empty: the file's stem
  double step_m = 5.0;
  double pit_entry_m = -1.0;  // < 0: none (both or neither)
  double pit_exit_m = -1.0;
  engine::track::CurvatureOptions curvature;
  std::string out_csv;  // empty: write nothing
};
Report import_track(const TrackImportRequest& request);

// Show a track (built-in name, segment JSON or line CSV) sampled at step_m.
struct TrackShowRequest {
  std::string track;
  double step_m = 5.0;
};
Report show_track(const TrackShowRequest& request);

// Derive a segment description from a racing-line CSV and write it as JSON to out_json.
struct TrackDeriveRequest {
  std::string path;
  std::string name;           // empty: the file's stem
  double step_m = 2.0;        // fitting grid
  double pit_entry_m = -1.0;  // < 0: none
  double pit_exit_m = -1.0;
  int race_laps = 0;  // the circuit's race laps, kept in the description; 0: none
  // Active-aero activation zones (2026 B7.1), kept in the description like race_laps.
  std::vector<engine::TrackZone> straight_mode_zones;
  engine::track::CurvatureOptions curvature;
  engine::track::FitOptions fit;
  std::string out_json;  // empty: write nothing (the document still carries the description)
  // Recorded as derived_from.line_file; empty: `path` as given. The built-ins record the path
  // relative to the repository (../shared/tracks/...) whatever directory derived them.
  std::string line_file_label;
};
struct Derivation {
  engine::track::SegmentDescription description;
  engine::track::FitQuality quality;
  double line_length_m = 0.0;
};
Derivation derive_description(const TrackDeriveRequest& request);
Report derive_track(const TrackDeriveRequest& request);

// The request that reproduces a derived description from its own derived_from record, reading
// the line from `line_path` (where that line is on this machine).
TrackDeriveRequest rederive_request(const engine::track::SegmentDescription& description,
                                    const std::string& line_path);

}  // namespace pitwall::api
