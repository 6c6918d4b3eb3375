#pragma once
// Maps for the race API tests, fitted once per test executable on engine/map's synthetic
// lap-time surface scaled to the f1-2021 car at Bahrain (83.8 MJ per lap for 110 kg over 57
// laps, masses 752-862 kg), and written as map artifacts (api::map_to_json) with the provenance
// the map build would give them, so resolve_race's checks run on them as on real maps. The
// in-lap and out-lap maps are the same surface with their own variant: the tests check the
// plumbing of pit stops, not pit-lane physics.
#include <unistd.h>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "api/map_build.hpp"
#include "api/map_json.hpp"
#include "api/race_setup.hpp"
#include "engine/map/map_fit.hpp"
#include "engine/map/synthetic.hpp"
#include "tests/support/isolated_data_dir.hpp"
#include "tests/support/run_cli.hpp"

namespace pitwall::race_api_test {

inline constexpr double kLhv = 43.44e6;
inline constexpr double kNominalFuelJ = 110.0 * kLhv / 57.0;

inline const engine::LapTimeMap& synthetic_map() {
  static const engine::LapTimeMap map = [] {
    engine::SyntheticSurface s;
    s.nominal_fuel_j = kNominalFuelJ;
    engine::SyntheticGrid g = engine::compact_grid();
    g.mass_lo_kg = 752.0;
    g.mass_hi_kg = 862.0;
    g.noise_s = 0.002;
    return engine::fit_lap_time_map(engine::synthetic_points(s, g), engine::MapFitOptions{}).map;
  }();
  return map;
}

struct MapFiles {
  std::filesystem::path dir;
  std::string normal, in_lap, out_lap;  // bahrain, f1-2021, f1-2014-2021
  std::string spa;                      // built for another track
  std::string other_car;                // built for f1-2021-public
  std::string no_provenance;            // a map file without provenance
  std::shared_ptr<void> cleanup;        // removes dir when the process ends
};

inline std::string write_map(const std::filesystem::path& dir, const std::string& name,
                             const nlohmann::json& provenance) {
  const auto path = dir / (name + ".json");
  std::ofstream(path) << api::map_to_json(synthetic_map(), provenance).dump(1) << "\n";
  return path.string();
}

inline nlohmann::json provenance(const std::string& track, const std::string& car,
                                 const std::string& variant) {
  api::MapInputs in;
  in.track = track;
  in.car = car;
  in.variant = variant;
  return api::race_map_provenance(in);
}

// Written once per process into a fresh temporary folder, removed at exit.
inline const MapFiles& map_files() {
  static const MapFiles files = [] {
    MapFiles f;
    // PITWALL_RACE_API_MAP_DIR keeps the maps (for trying the CLI on them by hand).
    const char* keep = std::getenv("PITWALL_RACE_API_MAP_DIR");
    f.dir = keep != nullptr && *keep != '\0'
                ? std::filesystem::path(keep)
                : std::filesystem::temp_directory_path() /
                      ("pitwall-race-api-" + std::to_string(::getpid()));
    std::filesystem::create_directories(f.dir);
    if (keep == nullptr || *keep == '\0') {
      f.cleanup = std::shared_ptr<void>(nullptr, [dir = f.dir](void*) {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
      });
    }
    f.normal = write_map(f.dir, "bahrain-nominal", provenance("bahrain", "f1-2021", "nominal"));
    f.in_lap = write_map(f.dir, "bahrain-in-lap", provenance("bahrain", "f1-2021", "in-lap"));
    f.out_lap = write_map(f.dir, "bahrain-out-lap", provenance("bahrain", "f1-2021", "out-lap"));
    f.spa = write_map(f.dir, "spa-nominal", provenance("spa", "f1-2021", "nominal"));
    f.other_car =
        write_map(f.dir, "bahrain-public-car", provenance("bahrain", "f1-2021-public", "nominal"));
    f.no_provenance = write_map(f.dir, "anonymous", nlohmann::json::object());
    // An empty cache and a data folder without the shipped maps (data/maps): no map is found by
    // its inputs unless a test puts one there.
    const auto cache = f.dir / "cache";
    std::filesystem::create_directories(cache);
    ::setenv("PITWALL_CACHE_DIR", cache.c_str(), 1);
    // Set before any server or CLI process is started: they inherit it.
    testing::use_data_dir_without_maps(f.dir / "data");
    return f;
  }();
  return files;
}

// A race on the synthetic maps, named like the CLI names its flags.
inline api::RaceBase bahrain(int laps = 57) {
  api::RaceBase b;
  b.laps = laps;
  b.maps.normal.file_or_id = map_files().normal;
  return b;
}

inline api::RaceBase bahrain_with_pit_maps(int laps = 57) {
  api::RaceBase b = bahrain(laps);
  b.maps.in_lap.file_or_id = map_files().in_lap;
  b.maps.out_lap.file_or_id = map_files().out_lap;
  return b;
}

// The first problem's field and the whole message of the InputError f throws.
struct Problem {
  std::string field;
  std::string message;  // all problems, as printed
  std::string limit;
};
template <class F>
Problem input_error(F&& f) {
  try {
    f();
  } catch (const engine::InputError& e) {
    return {e.problems().front().field, e.what(), e.problems().front().limit};
  }
  return {"no error", "", ""};
}

using testing::CliRun;

// Runs the real binary, stderr apart: stdout is the document the tests parse.
inline CliRun pitwall(const std::string& args) {
  return testing::run_cli(args, testing::Stderr::kSeparate);
}

}  // namespace pitwall::race_api_test
