#pragma once
#include <cstddef>
#include <filesystem>
#include <string>

namespace pitwall::api {

// The folder holding built-in cars, regulations, tracks and maps: $PITWALL_DATA_DIR when set,
// else the repository's data/ (the container sets PITWALL_DATA_DIR to its installed copy).
std::filesystem::path data_dir();

// Where computed artifacts are kept between runs (map builds and fitted maps): $PITWALL_CACHE_DIR
// when set, else $XDG_CACHE_HOME/pitwall, else ~/.cache/pitwall. Created on first use.
std::filesystem::path cache_dir();

// The shared public data beside the checkout (racing lines in tracks/racelines, read in place,
// never copied into the repository): the build's PITWALL_SHARED_DIR, ../shared by default.
std::filesystem::path shared_dir();

// The longest built-in name: names are 1..kBuiltinNameMax characters of [a-z0-9._-].
inline constexpr std::size_t kBuiltinNameMax = 64;

// The one rule for names, built-in or of objects stored through the service (tracks, cars,
// regulation sets, grids, fitted cars): 1..kBuiltinNameMax characters of [a-z0-9._-], so that a
// name is safe as a file name and in a listing. check_name throws engine::InputError naming
// `field` and the rule (never echoing the value) when `name` is not one.
bool is_plain_name(const std::string& name);
void check_name(const std::string& name, const std::string& field);

// data_dir() / kind / (name + ".json"), e.g. ("cars", "f1-2021"). Throws engine::InputError
// naming the field and the names that exist when there is no such file, and naming the field
// and the form of a name when `name` is not one (the message never shows the folder).
std::filesystem::path builtin_file(const std::string& kind, const std::string& name,
                                   const std::string& field);

}  // namespace pitwall::api
