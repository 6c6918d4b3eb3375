// openapi_synthetic_map DIR [VARIANT...]: writes lap-time maps for Bahrain, f1-2021, f1-2014-2021,
// the default grid and step 5 m into DIR/<id prefix>.json, fitted on engine/map's synthetic
// surface (as the race use-case tests in tests/api do) with the provenance a real build would give
// them. The API conformance test (conformance.py) points the server's PITWALL_CACHE_DIR at DIR/..
// so that plan, sweep and MPC requests find a map by their inputs without hours of lap solves.
// Prints one line per map: "<variant> <map id> <path>".
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "api/map_build.hpp"
#include "api/map_json.hpp"
#include "api/race_setup.hpp"
#include "engine/map/map_fit.hpp"
#include "engine/map/synthetic.hpp"
#include "engine/model/error.hpp"

namespace {

// 110 kg of fuel at 43.44 MJ/kg over Bahrain's 57 laps: the nominal lap's fuel energy.
constexpr double kNominalFuelJ = 110.0 * 43.44e6 / 57.0;

pitwall::engine::LapTimeMap fit_synthetic() {
  pitwall::engine::SyntheticSurface s;
  s.nominal_fuel_j = kNominalFuelJ;
  pitwall::engine::SyntheticGrid g = pitwall::engine::compact_grid();
  g.mass_lo_kg = 752.0;  // car without fuel ... with the full 110 kg
  g.mass_hi_kg = 862.0;
  g.noise_s = 0.002;
  return pitwall::engine::fit_lap_time_map(pitwall::engine::synthetic_points(s, g),
                                           pitwall::engine::MapFitOptions{})
      .map;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DIR [nominal|in-lap|out-lap ...]\n", argv[0]);
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    std::vector<std::string> variants;
    for (int i = 2; i < argc; ++i) variants.emplace_back(argv[i]);
    if (variants.empty()) variants = {"nominal", "in-lap", "out-lap"};
    const auto map = fit_synthetic();
    for (const auto& variant : variants) {
      pitwall::api::MapInputs in;
      in.variant = variant;
      const auto provenance = pitwall::api::race_map_provenance(in);
      const std::string id = provenance.at("map_id").get<std::string>();
      const auto path = dir / (id.substr(0, 16) + ".json");
      std::ofstream(path) << pitwall::api::map_to_json(map, provenance).dump(1) << "\n";
      std::printf("%s %s %s\n", variant.c_str(), id.c_str(), path.c_str());
    }
  } catch (const pitwall::engine::InputError& e) {
    std::fprintf(stderr, "openapi_synthetic_map: %s\n", e.what());
    return 1;
  }
  return 0;
}
