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

}  // namespace

engine::Track resolve_track(const std::string& name_or_path, double step_m,
                            const std::string& field) {
  if (ends_with(name_or_path, ".csv")) {
    const auto line = read_line_file(name_or_path, field);
    engine::track::LineTrackOptions options;
    options.step_m = step_m;
    return engine::track::track_from_line(line, std::filesystem::path(name_or_path).stem().string(),
                                          options);
  }
  const std::filesystem::path path = ends_with(name_or_path, ".json")
                                         ? std::filesystem::path(name_or_path)
                                         : builtin_file("tracks", name_or_path, field);
  const auto description = read_segment_file(path, field);
  return engine::track::sample_segments(description, step_m, path.string(), "step_m");
}

}  // namespace pitwall::api
