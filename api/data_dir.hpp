#pragma once
#include <cstddef>
#include <filesystem>
#include <string>

namespace pitwall::api {

// The folder holding built-in cars, regulations, tracks and maps, found at run time (no path is
// compiled in, so that an installed tree can be moved), the first of:
//   1. $PITWALL_DATA_DIR when set;
//   2. an installed tree: <prefix>/share/pitwall/data for the binary <prefix>/bin/pitwall (the
//      running executable, /proc/self/exe, symbolic links resolved), when it exists;
//   3. a build tree: the folder named by the file `pitwall-data-dir` that CMake writes into the
//      build directory (one line, a path relative to that directory: the source tree's data/),
//      looked for in the executable's folder and each folder above it.
// With none of them, the installed location of 2 (which then holds nothing: every built-in name
// is unknown). docs/building.md.
std::filesystem::path data_dir();

// The folder that holds data/, openapi.yaml and server/dashboard/ as shipped: <prefix>/share/
// pitwall or the source tree, found as in 2 and 3 of data_dir() (never from $PITWALL_DATA_DIR,
// which may name a copy of data/ alone, e.g. in the tests).
std::filesystem::path resource_dir();

// Where computed artifacts are kept between runs (map builds and fitted maps): $PITWALL_CACHE_DIR
// when set, else $XDG_CACHE_HOME/pitwall, else ~/.cache/pitwall. Created on first use.
std::filesystem::path cache_dir();

// The shared public data beside the checkout (racing lines in tracks/racelines, read in place,
// never copied into the repository): $PITWALL_SHARED_DIR when set, else the folder named by the
// build tree's `pitwall-shared-dir` file (the build's PITWALL_SHARED_DIR, ../shared beside the
// checkout by default; looked for as in 3 of data_dir()), else ../shared from the working
// directory.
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
