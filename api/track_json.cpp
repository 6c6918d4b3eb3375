#include "api/track_json.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "engine/model/error.hpp"
#include "engine/race/race_limits.hpp"

namespace pitwall::api {
namespace {

using engine::InputError;
using engine::track::Segment;
using engine::track::SegmentDescription;
using engine::track::SegmentKind;
using nlohmann::json;

constexpr std::uintmax_t kMaxTrackFileBytes = 64u << 20;  // far above any real track file

// Strict access to one JSON object: every key must be expected, every required key present.
class ObjectReader {
 public:
  ObjectReader(const json& value, std::string where, std::string source)
      : value_(value), where_(std::move(where)), source_(std::move(source)) {
    if (!value_.is_object()) fail(where_, "must be a JSON object", "{...}");
  }

  void allow_only(std::initializer_list<const char*> keys) const {
    for (const auto& [key, unused] : value_.items()) {
      bool known = false;
      std::string list;
      for (const char* k : keys) {
        known = known || key == k;
        list += (list.empty() ? "" : ", ") + std::string(k);
      }
      if (!known) fail(path(key), "is not a known field", "one of: " + list);
    }
  }
  bool has(const char* key) const { return value_.contains(key); }
  const json& get(const char* key) const {
    if (!has(key)) fail(path(key), "is missing", "required");
    return value_.at(key);
  }
  double number(const char* key) const {
    const json& v = get(key);
    if (!v.is_number()) fail(path(key), "must be a number, found " + v.dump(), "a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(path(key), "must be finite", "a finite number");
    return d;
  }
  std::string string(const char* key) const {
    const json& v = get(key);
    if (!v.is_string()) fail(path(key), "must be a string, found " + v.dump(), "a string");
    return v.get<std::string>();
  }
  std::string path(const std::string& key) const {
    return where_.empty() ? key : where_ + "/" + key;  // a JSON pointer (RFC 6901)
  }
  [[noreturn]] void fail(const std::string& at, const std::string& message,
                         const std::string& limit) const {
    throw InputError(source_ + ": " + (at.empty() ? "(document)" : at), message, limit);
  }

 private:
  const json& value_;
  std::string where_, source_;
};

Segment segment_from_json(const json& value, const std::string& where, const std::string& source) {
  const ObjectReader r(value, where, source);
  const std::string kind = r.string("kind");
  Segment s;
  if (kind == "straight") {
    r.allow_only({"kind", "length_m", "slope_rad"});
    s.kind = SegmentKind::kStraight;
  } else if (kind == "arc") {
    r.allow_only({"kind", "length_m", "radius_m", "turn", "slope_rad"});
    s.kind = SegmentKind::kArc;
    const double radius = r.number("radius_m");
    const double min_radius = 1.0 / engine::track::kMaxSegmentCurvaturePerM;
    if (!(radius >= min_radius)) {
      r.fail(r.path("radius_m"), "radius " + json(radius).dump() + " m is too small",
             ">= " + json(min_radius).dump() + " m");
    }
    const std::string turn = r.string("turn");
    if (turn != "left" && turn != "right") {
      r.fail(r.path("turn"), "must be \"left\" or \"right\", found \"" + turn + "\"",
             "left or right");
    }
    s.curvature_start_per_m = s.curvature_end_per_m = (turn == "left" ? 1.0 : -1.0) / radius;
  } else if (kind == "clothoid") {
    r.allow_only({"kind", "length_m", "curvature_start_per_m", "curvature_end_per_m", "slope_rad"});
    s.kind = SegmentKind::kClothoid;
    s.curvature_start_per_m = r.number("curvature_start_per_m");
    s.curvature_end_per_m = r.number("curvature_end_per_m");
  } else {
    r.fail(r.path("kind"), "unknown segment kind \"" + kind + "\"", "straight, arc or clothoid");
  }
  s.length_m = r.number("length_m");
  if (r.has("slope_rad")) s.slope_rad = r.number("slope_rad");
  return s;
}

double round_to(double v, double per_unit) {
  return std::round(v * per_unit) / per_unit;
}

nlohmann::ordered_json segment_to_json(const Segment& s) {
  nlohmann::ordered_json j;
  j["kind"] = engine::track::to_string(s.kind);
  j["length_m"] = s.length_m;
  if (s.kind == SegmentKind::kArc) {
    j["radius_m"] = round_to(1.0 / std::abs(s.curvature_start_per_m), 1e2);
    j["turn"] = s.curvature_start_per_m > 0.0 ? "left" : "right";
  }
  if (s.kind == SegmentKind::kClothoid) {
    j["curvature_start_per_m"] = s.curvature_start_per_m;
    j["curvature_end_per_m"] = s.curvature_end_per_m;
  }
  if (s.slope_rad != 0.0) j["slope_rad"] = s.slope_rad;
  return j;
}

nlohmann::ordered_json derivation_to_json(const engine::track::DerivationRecord& d) {
  nlohmann::ordered_json j;
  j["line_file"] = d.line_file;
  j["line_length_m"] = d.line_length_m;
  j["step_m"] = d.step_m;
  j["median_half_width_m"] = d.median_half_width_m;
  j["gaussian_sigma_m"] = d.gaussian_sigma_m;
  j["segment_cost_m"] = d.segment_cost_m;
  j["curvature_floor_per_m"] = d.curvature_floor_per_m;
  j["apex_weight"] = d.apex_weight;
  j["apex_half_width_m"] = d.apex_half_width_m;
  j["straight_max_curvature_per_m"] = d.straight_max_curvature_per_m;
  j["straight_max_heading_rad"] = d.straight_max_heading_rad;
  j["arc_max_relative_change"] = d.arc_max_relative_change;
  return j;
}

std::string read_text(const std::filesystem::path& path, const std::string& field) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(field, "no such file '" + path.string() + "'", "an existing file");
  }
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size > kMaxTrackFileBytes) {
    throw InputError(field, "file '" + path.string() + "' is too large or unreadable",
                     "at most " + std::to_string(kMaxTrackFileBytes >> 20) + " MiB");
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) throw InputError(field, "cannot read file '" + path.string() + "'", "a readable file");
  return text.str();
}

}  // namespace

SegmentDescription segments_from_json(const json& doc, const std::string& source) {
  const ObjectReader r(doc, "", source);
  r.allow_only({"name", "length_m", "pit_entry_m", "pit_exit_m", "race_laps", "straight_mode_zones",
                "derived_from", "segments"});
  SegmentDescription d;
  d.name = r.string("name");
  if (d.name.empty()) r.fail("name", "must not be empty", "a name");
  const json& segments = r.get("segments");
  if (!segments.is_array()) r.fail("segments", "must be an array", "[...]");
  for (std::size_t i = 0; i < segments.size(); ++i) {
    d.segments.push_back(segment_from_json(segments[i], "segments/" + std::to_string(i), source));
  }
  if (r.has("pit_entry_m") != r.has("pit_exit_m")) {
    r.fail(r.has("pit_entry_m") ? "pit_exit_m" : "pit_entry_m", "is missing",
           "pit_entry_m and pit_exit_m both or neither");
  }
  if (r.has("pit_entry_m")) {
    d.pit_entry_m = r.number("pit_entry_m");
    d.pit_exit_m = r.number("pit_exit_m");
    for (const auto& [v, key] :
         {std::pair{d.pit_entry_m, "pit_entry_m"}, std::pair{d.pit_exit_m, "pit_exit_m"}}) {
      if (v < 0.0) r.fail(key, "must not be negative", ">= 0 m");
    }
  }
  if (r.has("race_laps")) {
    const double laps = r.number("race_laps");
    // A track's race laps are a race's laps: the race setup's row states their range.
    const auto& row = engine::limit_named(engine::race_setup_limit_table(), "laps");
    if (!(row.contains(laps) && std::floor(laps) == laps))
      r.fail("race_laps", "must be a whole number of laps", engine::limit_text(row, "race_laps"));
    d.race_laps = static_cast<int>(laps);
  }
  if (r.has("straight_mode_zones")) {
    // Active-aero activation zones (2026 B7.1): [start_m, end_m) along the line.
    const json& zones = r.get("straight_mode_zones");
    if (!zones.is_array())
      r.fail("straight_mode_zones", "must be an array", "[{start_m, end_m}, ...]");
    for (std::size_t i = 0; i < zones.size(); ++i) {
      const ObjectReader z(zones[i], "straight_mode_zones/" + std::to_string(i), source);
      z.allow_only({"start_m", "end_m"});
      d.straight_mode_zones.push_back({z.number("start_m"), z.number("end_m")});
    }
  }
  if (r.has("derived_from")) {
    const ObjectReader o(r.get("derived_from"), "derived_from", source);
    o.allow_only({"line_file", "line_length_m", "step_m", "median_half_width_m", "gaussian_sigma_m",
                  "segment_cost_m", "curvature_floor_per_m", "apex_weight", "apex_half_width_m",
                  "straight_max_curvature_per_m", "straight_max_heading_rad",
                  "arc_max_relative_change"});
    d.derived = true;
    auto& rec = d.derivation;
    rec.line_file = o.string("line_file");
    rec.line_length_m = o.number("line_length_m");
    rec.step_m = o.number("step_m");
    rec.median_half_width_m = o.number("median_half_width_m");
    rec.gaussian_sigma_m = o.number("gaussian_sigma_m");
    rec.segment_cost_m = o.number("segment_cost_m");
    rec.curvature_floor_per_m = o.number("curvature_floor_per_m");
    rec.apex_weight = o.number("apex_weight");
    rec.apex_half_width_m = o.number("apex_half_width_m");
    rec.straight_max_curvature_per_m = o.number("straight_max_curvature_per_m");
    rec.straight_max_heading_rad = o.number("straight_max_heading_rad");
    rec.arc_max_relative_change = o.number("arc_max_relative_change");
  }
  engine::track::validate(d, source);
  if (r.has("length_m")) {
    // A redundant total guards against a truncated or hand-edited segment list.
    const double stated = r.number("length_m");
    const double sum = d.length_m();
    if (std::abs(stated - sum) > 0.01) {
      r.fail("length_m",
             "is " + json(stated).dump() + " m but the segments add up to " +
                 json(round_to(sum, 1e3)).dump() + " m",
             "the sum of the segment lengths within 0.01 m");
    }
  }
  return d;
}

json to_json(const SegmentDescription& d) {
  return json::parse(to_json_text(d));
}

std::string to_json_text(const SegmentDescription& d) {
  nlohmann::ordered_json head;
  head["name"] = d.name;
  head["length_m"] = round_to(d.length_m(), 1e3);
  if (d.pit_entry_m >= 0.0) {
    head["pit_entry_m"] = d.pit_entry_m;
    head["pit_exit_m"] = d.pit_exit_m;
  }
  if (d.race_laps > 0) head["race_laps"] = d.race_laps;
  if (!d.straight_mode_zones.empty()) {
    nlohmann::ordered_json zones = nlohmann::ordered_json::array();
    for (const auto& z : d.straight_mode_zones)
      zones.push_back({{"start_m", z.start_m}, {"end_m", z.end_m}});
    head["straight_mode_zones"] = zones;
  }
  std::string out = "{\n";
  for (const auto& [key, value] : head.items()) {
    out += "  " + json(key).dump() + ": " + value.dump() + ",\n";
  }
  if (d.derived) out += "  \"derived_from\": " + derivation_to_json(d.derivation).dump() + ",\n";
  out += "  \"segments\": [\n";
  for (std::size_t i = 0; i < d.segments.size(); ++i) {
    out +=
        "    " + segment_to_json(d.segments[i]).dump() + (i + 1 < d.segments.size() ? ",\n" : "\n");
  }
  out += "  ]\n}\n";
  return out;
}

engine::track::Raceline read_line_file(const std::filesystem::path& path,
                                       const std::string& field) {
  return engine::track::parse_raceline_csv(read_text(path, field), path.string());
}

SegmentDescription read_segment_file(const std::filesystem::path& path, const std::string& field) {
  const std::string text = read_text(path, field);
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(path.string(), std::string("is not valid JSON: ") + e.what(),
                     "a JSON segment description");
  }
  return segments_from_json(doc, path.string());
}

void write_text_file(const std::filesystem::path& path, const std::string& text,
                     const std::string& field) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw InputError(field, "cannot write file '" + path.string() + "'", "a writable path");
}

}  // namespace pitwall::api
