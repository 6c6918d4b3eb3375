#pragma once
// Tracks as users name them: a built-in (data/tracks/NAME.json, a segment description), a
// segment-description JSON file, or a public racing-line CSV file.
#include <string>

#include "engine/model/track.hpp"

namespace pitwall::api {

// Resolves `name_or_path` and samples it at `step_m`. `field` names the input in errors (e.g.
// "--track"). Throws engine::InputError for unknown names and for bad files.
engine::Track resolve_track(const std::string& name_or_path, double step_m,
                            const std::string& field);

}  // namespace pitwall::api
