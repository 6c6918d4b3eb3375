#pragma once
// One scratch folder for the map tests' process, removed at exit, with an empty map cache in it
// as PITWALL_CACHE_DIR: a map is then only ever found in data/maps or where a test writes it.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace pitwall::map_test {

inline const std::filesystem::path& scratch_dir() {
  struct Dir {
    std::filesystem::path path;
    Dir() {
      path = std::filesystem::temp_directory_path() /
             ("pitwall-map-tests-" + std::to_string(::getpid()));
      std::filesystem::create_directories(path / "cache");
      ::setenv("PITWALL_CACHE_DIR", (path / "cache").c_str(), 1);
    }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

}  // namespace pitwall::map_test
