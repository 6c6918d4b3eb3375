#pragma once
// Tests that write their own (synthetic) lap-time maps must not see the shipped ones: a map is
// named by the hash of its inputs, so a synthetic Bahrain map has the id of data/maps'
// bahrain-default.json, and api::find_map searches data/maps before the cache. This makes a data
// folder of symlinks to every entry of the repository's data/ except maps/ and points
// PITWALL_DATA_DIR (api/data_dir.hpp) at it. setenv changes this process's environment, which
// every process it starts afterwards (pitwall serve, pitwall worker) inherits.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace pitwall::testing {

inline std::filesystem::path repository_data_dir() {
  return std::filesystem::path(PITWALL_SOURCE_DIR) / "data";
}

// Fills `dir` (created if needed) with symlinks to the entries of `source` but maps/; entries
// already there are kept, so calling it twice is harmless.
inline void make_data_dir_without_maps(
    const std::filesystem::path& dir, const std::filesystem::path& source = repository_data_dir()) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  for (const auto& e : fs::directory_iterator(source)) {
    const auto name = e.path().filename();
    const auto link = dir / name;
    if (name == "maps" || fs::exists(fs::symlink_status(link))) continue;
    if (e.is_directory()) {
      fs::create_directory_symlink(e.path(), link);
    } else {
      fs::create_symlink(e.path(), link);
    }
  }
}

// make_data_dir_without_maps(dir), then PITWALL_DATA_DIR=dir for this process and its children.
// The caller removes `dir` (remove_all removes the symlinks, never what they point to).
inline void use_data_dir_without_maps(const std::filesystem::path& dir) {
  make_data_dir_without_maps(dir);
  ::setenv("PITWALL_DATA_DIR", dir.c_str(), 1);
}

// The ids (provenance.map_id) of the maps shipped in the repository's data/maps, for the checks
// that a test does not see them.
inline std::vector<std::string> shipped_map_ids() {
  std::vector<std::string> ids;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(repository_data_dir() / "maps", ec)) {
    if (e.path().extension() != ".json") continue;
    std::ifstream in(e.path());
    const auto doc = nlohmann::json::parse(in, nullptr, false);
    if (doc.is_object() && doc.contains("provenance") && doc["provenance"].contains("map_id")) {
      ids.push_back(doc["provenance"]["map_id"].get<std::string>());
    }
  }
  return ids;
}

}  // namespace pitwall::testing
