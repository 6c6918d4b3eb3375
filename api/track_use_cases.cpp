#include "api/track_use_cases.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <optional>

#include "api/data_dir.hpp"
#include "api/track_json.hpp"
#include "engine/model/error.hpp"
#include "engine/track/corners.hpp"
#include "engine/track/line_track.hpp"
#include "engine/track/raceline.hpp"
#include "engine/track/resample.hpp"

namespace pitwall::api {
namespace {

using nlohmann::json;
namespace tr = engine::track;

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

double round_to(double v, double per_unit) {
  return std::round(v * per_unit) / per_unit;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string stem(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}

json optional_m(double v) {
  return v < 0.0 ? json(nullptr) : json(round_to(v, 1e3));
}

json segment_counts_json(const tr::SegmentDescription& d) {
  const auto c = tr::count_segments(d);
  return {{"straights", c.straights},
          {"arcs", c.arcs},
          {"clothoids", c.clothoids},
          {"total", c.total()}};
}

// What a track argument resolved to, with the input it came from.
struct LoadedTrack {
  engine::Track track;
  std::string kind;  // "line", "segments" or "builtin"
  std::string file;
  std::optional<tr::Raceline> line;
  std::optional<tr::SegmentDescription> description;
};

LoadedTrack load_track(const std::string& name_or_path, double step_m, const std::string& field) {
  LoadedTrack t;
  if (ends_with(name_or_path, ".csv")) {
    t.kind = "line";
    t.file = name_or_path;
    t.line = read_line_file(name_or_path, field);
    tr::LineTrackOptions options;
    options.step_m = step_m;
    t.track = tr::track_from_line(*t.line, stem(name_or_path), options);
    return t;
  }
  const bool is_file = ends_with(name_or_path, ".json");
  t.kind = is_file ? "segments" : "builtin";
  t.file = is_file ? name_or_path : builtin_file("tracks", name_or_path, field).string();
  t.description = read_segment_file(t.file, field);
  t.track = tr::sample_segments(*t.description, step_m, t.file, "step_m");
  return t;
}

// The summary shared by import and show: a key/value table and the corner list.
Report summary_report(const LoadedTrack& t) {
  const engine::Track& track = t.track;
  const auto corners = tr::find_corners(track);
  double heading = 0.0, k_max = 0.0;
  for (double k : track.curvature_per_m) {
    heading += k * track.step_m;
    k_max = std::max(k_max, std::abs(k));
  }
  Report r;
  json& doc = r.document;
  doc["name"] = track.name;
  doc["kind"] = t.kind;
  doc["file"] = t.file;
  doc["length_m"] = round_to(track.length_m, 1e3);
  doc["samples"] = track.size();
  doc["step_m"] = track.step_m;
  doc["pit_entry_m"] = optional_m(track.pit_entry_m);
  doc["pit_exit_m"] = optional_m(track.pit_exit_m);
  doc["heading_change_deg"] = round_to(heading * kDegPerRad, 1e3);
  doc["min_radius_m"] = k_max > 0.0 ? json(round_to(1.0 / k_max, 1e2)) : json(nullptr);
  doc["segments"] = t.description ? segment_counts_json(*t.description) : json(nullptr);
  if (t.description && t.description->derived) {
    doc["derived_from"] = {{"line_file", t.description->derivation.line_file},
                           {"line_length_m", t.description->derivation.line_length_m}};
  }
  if (t.line) {
    double min_width = 0.0;
    if (t.line->has_widths) {
      min_width = 1e300;
      for (std::size_t j = 0; j < t.line->size(); ++j) {
        min_width = std::min(min_width, t.line->width_left_m[j] + t.line->width_right_m[j]);
      }
    }
    doc["line"] = {{"points", t.line->size()},
                   {"has_widths", t.line->has_widths},
                   {"min_track_width_m", t.line->has_widths ? json(min_width) : json(nullptr)},
                   {"has_slope", t.line->has_slope},
                   {"dropped_closing_repeat", t.line->dropped_closing_repeat}};
  }
  json corner_list = json::array();
  Table corner_table{"Corners (|curvature| >= 1/400 m)",
                     {"corner", "s_apex_m", "min_radius_m", "turn", "s_start_m", "s_end_m"},
                     {}};
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const auto& c = corners[i];
    const char* turn = c.direction > 0 ? "left" : "right";
    corner_list.push_back({{"number", i + 1},
                           {"s_apex_m", round_to(c.s_apex_m, 1e1)},
                           {"min_radius_m", round_to(c.min_radius_m, 1e1)},
                           {"turn", turn},
                           {"s_start_m", round_to(c.s_start_m, 1e1)},
                           {"s_end_m", round_to(c.s_end_m, 1e1)}});
    corner_table.rows.push_back({json(i + 1), round_to(c.s_apex_m, 1e1),
                                 round_to(c.min_radius_m, 1e1), turn, round_to(c.s_start_m, 1e1),
                                 round_to(c.s_end_m, 1e1)});
  }
  doc["corners"] = corner_list;

  Table info{"Track " + track.name, {"quantity", "value"}, {}};
  for (const char* key : {"kind", "file", "length_m", "samples", "step_m", "pit_entry_m",
                          "pit_exit_m", "heading_change_deg", "min_radius_m"}) {
    info.rows.push_back({key, doc[key]});
  }
  info.rows.push_back({"corners", corners.size()});
  if (t.description) {
    const auto c = tr::count_segments(*t.description);
    info.rows.push_back({"segments (straight/arc/clothoid)", std::to_string(c.straights) + "/" +
                                                                 std::to_string(c.arcs) + "/" +
                                                                 std::to_string(c.clothoids)});
  }
  if (t.line) {
    info.rows.push_back({"line points", t.line->size()});
    info.rows.push_back({"line has widths", t.line->has_widths ? "yes" : "no"});
    info.rows.push_back({"line has slope", t.line->has_slope ? "yes" : "no"});
  }
  info.name = "summary";
  corner_table.name = "corners";
  r.tables.push_back(std::move(info));
  r.tables.push_back(std::move(corner_table));
  return r;
}

std::string sampled_csv(const engine::Track& t) {
  std::string out = "s_m,curvature_per_m,slope_rad\n";
  char buf[128];
  for (std::size_t i = 0; i < t.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.4f,%.9f,%.6f\n", t.s_m[i], t.curvature_per_m[i],
                  t.slope_rad[i]);
    out += buf;
  }
  return out;
}

}  // namespace

Report import_track(const TrackImportRequest& request) {
  LoadedTrack t;
  t.kind = "line";
  t.file = request.path;
  t.line = read_line_file(request.path, "path");
  tr::LineTrackOptions options;
  options.step_m = request.step_m;
  options.curvature = request.curvature;
  options.pit_entry_m = request.pit_entry_m;
  options.pit_exit_m = request.pit_exit_m;
  t.track = tr::track_from_line(*t.line, request.name.empty() ? stem(request.path) : request.name,
                                options);
  Report r = summary_report(t);
  r.document["curvature_smoothing"] = {
      {"median_half_width_m", request.curvature.median_half_width_m},
      {"gaussian_sigma_m", request.curvature.gaussian_sigma_m}};
  if (!request.out_csv.empty()) {
    write_text_file(request.out_csv, sampled_csv(t.track), "out");
    r.document["out"] = request.out_csv;
    r.notes.push_back("wrote " + std::to_string(t.track.size()) + " samples to " + request.out_csv);
  }
  return r;
}

Report show_track(const TrackShowRequest& request) {
  return summary_report(load_track(request.track, request.step_m, "track"));
}

Derivation derive_description(const TrackDeriveRequest& request) {
  const tr::Raceline line = read_line_file(request.path, "path");
  const tr::ArcLength arc = tr::closed_arc_length(line.x_m, line.y_m);
  tr::check_step(request.step_m, arc.length_m, "step_m");
  tr::check_pit_positions(request.pit_entry_m, request.pit_exit_m, arc.length_m, "pit_entry_m",
                          "pit_exit_m");
  const auto profile = tr::line_curvature_profile(line, request.curvature);
  const std::size_t n = tr::sample_count(arc.length_m, request.step_m);
  const double h = arc.length_m / static_cast<double>(n);
  std::vector<double> cells(n);
  for (std::size_t i = 0; i < n; ++i) {
    cells[i] = profile.mean(static_cast<double>(i) * h, static_cast<double>(i + 1) * h);
  }

  Derivation out;
  out.line_length_m = arc.length_m;
  tr::SegmentDescription& d = out.description;
  d.name = request.name.empty() ? stem(request.path) : request.name;
  d.derived = true;
  d.derivation.line_file = request.line_file_label.empty() ? request.path : request.line_file_label;
  d.derivation.line_length_m = round_to(arc.length_m, 1e3);
  d.derivation.step_m = request.step_m;
  d.derivation.median_half_width_m = request.curvature.median_half_width_m;
  d.derivation.gaussian_sigma_m = request.curvature.gaussian_sigma_m;
  d.derivation.segment_cost_m = request.fit.segment_cost_m;
  d.derivation.curvature_floor_per_m = request.fit.curvature_floor_per_m;
  d.derivation.apex_weight = request.fit.apex_weight;
  d.derivation.apex_half_width_m = request.fit.apex_half_width_m;
  d.derivation.straight_max_curvature_per_m = request.fit.straight_max_curvature_per_m;
  d.derivation.straight_max_heading_rad = request.fit.straight_max_heading_rad;
  d.derivation.arc_max_relative_change = request.fit.arc_max_relative_change;
  d.pit_entry_m = request.pit_entry_m < 0.0 ? -1.0 : request.pit_entry_m;
  d.pit_exit_m = request.pit_exit_m < 0.0 ? -1.0 : request.pit_exit_m;
  d.race_laps = request.race_laps;
  d.straight_mode_zones = request.straight_mode_zones;
  d.segments = tr::fit_segments(cells, arc.length_m, request.fit);
  tr::validate(d, d.name + " (derived)");
  out.quality = tr::fit_quality(cells, arc.length_m, d.segments, request.fit.curvature_floor_per_m);
  return out;
}

Report derive_track(const TrackDeriveRequest& request) {
  const Derivation dv = derive_description(request);
  const tr::SegmentDescription& d = dv.description;
  const double length = d.length_m();
  const double error_m = length - dv.line_length_m;
  Report r;
  json& doc = r.document;
  doc["name"] = d.name;
  doc["line_file"] = request.path;
  doc["line_length_m"] = round_to(dv.line_length_m, 1e3);
  doc["length_m"] = round_to(length, 1e3);
  doc["length_error_m"] = round_to(error_m, 1e3);
  doc["length_error_percent"] = 100.0 * error_m / dv.line_length_m;
  doc["segments"] = segment_counts_json(d);
  doc["pit_entry_m"] = optional_m(d.pit_entry_m);
  doc["pit_exit_m"] = optional_m(d.pit_exit_m);
  doc["fit"] = {
      {"rms_relative_error", dv.quality.rms_relative_error},
      {"max_abs_error_per_m", dv.quality.max_abs_error_per_m},
      {"heading_change_line_deg", dv.quality.heading_change_profile_rad * kDegPerRad},
      {"heading_change_segments_deg", dv.quality.heading_change_segments_rad * kDegPerRad}};
  doc["description"] = to_json(d);
  const auto c = tr::count_segments(d);
  Table t{"Derived " + d.name, {"quantity", "value"}, {}};
  t.rows = {{"line length_m", doc["line_length_m"]},
            {"segments length_m", doc["length_m"]},
            {"length error_m", doc["length_error_m"]},
            {"segments", c.total()},
            {"straights", c.straights},
            {"arcs", c.arcs},
            {"clothoids", c.clothoids},
            {"pit_entry_m", doc["pit_entry_m"]},
            {"pit_exit_m", doc["pit_exit_m"]},
            {"rms relative curvature error", dv.quality.rms_relative_error},
            {"max curvature error_per_m", dv.quality.max_abs_error_per_m},
            {"heading change line_deg", doc["fit"]["heading_change_line_deg"]},
            {"heading change segments_deg", doc["fit"]["heading_change_segments_deg"]}};
  t.name = "summary";
  r.tables.push_back(std::move(t));
  if (!request.out_json.empty()) {
    write_text_file(request.out_json, to_json_text(d), "out");
    doc["out"] = request.out_json;
    r.notes.push_back("wrote " + std::to_string(c.total()) + " segments to " + request.out_json);
  }
  return r;
}

TrackDeriveRequest rederive_request(const tr::SegmentDescription& d, const std::string& line_path) {
  TrackDeriveRequest q;
  q.path = line_path;
  q.line_file_label = d.derivation.line_file;
  q.name = d.name;
  q.step_m = d.derivation.step_m;
  q.pit_entry_m = d.pit_entry_m;
  q.pit_exit_m = d.pit_exit_m;
  q.race_laps = d.race_laps;
  q.straight_mode_zones = d.straight_mode_zones;
  q.curvature.median_half_width_m = d.derivation.median_half_width_m;
  q.curvature.gaussian_sigma_m = d.derivation.gaussian_sigma_m;
  q.fit.segment_cost_m = d.derivation.segment_cost_m;
  q.fit.curvature_floor_per_m = d.derivation.curvature_floor_per_m;
  q.fit.apex_weight = d.derivation.apex_weight;
  q.fit.apex_half_width_m = d.derivation.apex_half_width_m;
  q.fit.straight_max_curvature_per_m = d.derivation.straight_max_curvature_per_m;
  q.fit.straight_max_heading_rad = d.derivation.straight_max_heading_rad;
  q.fit.arc_max_relative_change = d.derivation.arc_max_relative_change;
  return q;
}

}  // namespace pitwall::api
