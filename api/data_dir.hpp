#pragma once
#include <filesystem>
#include <string>

namespace pitwall::api {

// The folder holding built-in cars, regulations, tracks and maps: $PITWALL_DATA_DIR when set,
// else the repository's data/ (the container sets PITWALL_DATA_DIR to its installed copy).
std::filesystem::path data_dir();

// data_dir() / kind / (name + ".json"), e.g. ("cars", "f1-2021"). Throws engine::InputError
// naming the field and the names that exist when there is no such file.
std::filesystem::path builtin_file(const std::string& kind, const std::string& name,
                                   const std::string& field);

}  // namespace pitwall::api
