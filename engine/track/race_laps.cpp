#include "engine/track/race_laps.hpp"

#include <algorithm>
#include <cctype>

namespace pitwall::engine::track {

const std::vector<RaceLaps>& racing_line_race_laps() {
  // Grand Prix: the laps of the circuit's Formula 1 Grand Prix on its official layout.
  auto gp = [](std::vector<std::string> names, int laps, std::string event, std::string note = {}) {
    return RaceLaps{std::move(names), laps, RaceLapsBasis::kGrandPrix, std::move(event),
                    std::move(note)};
  };
  // Race distance: no Grand Prix was held there, so the Sporting Regulations' rule, the fewest
  // laps exceeding 305 km, on the racing line's length (../shared/tracks/README.md).
  auto distance = [](std::vector<std::string> names, int laps, std::string event) {
    return RaceLaps{std::move(names), laps, RaceLapsBasis::kRaceDistance, std::move(event), {}};
  };
  static const std::vector<RaceLaps> table = {
      gp({"austin"}, 56, "United States GP (Circuit of the Americas)"),
      gp({"brandshatch"}, 75, "British GP 1986",
         "the line is today's 3.9 km Grand Prix circuit; the 1986 race ran 75 laps of the "
         "4.21 km layout of the time"),
      gp({"budapest"}, 70, "Hungarian GP"),
      gp({"catalunya"}, 66, "Spanish GP"),
      gp({"hockenheim"}, 67, "German GP"),
      gp({"ims"}, 73, "United States GP 2000-07",
         "the line is the 2.5-mile oval (4 corners, radii of 225 m and more), not the 4.19 km "
         "road course the Grand Prix ran on"),
      gp({"melbourne"}, 58, "Australian GP"),
      gp({"mexicocity"}, 71, "Mexico City GP"),
      gp({"montreal"}, 70, "Canadian GP"),
      gp({"monza"}, 53, "Italian GP"),
      // 3974.9 m: 76 laps are 302.1 km, 77 laps 306.1 km.
      distance({"moscowraceway"}, 77, "305 km rule on the 3974.9 m line"),
      // 2260.3 m: 134 laps are 302.9 km, 135 laps 305.1 km.
      distance({"norisring"}, 135, "305 km rule on the 2260.3 m line"),
      gp({"nuerburgring"}, 60, "Eifel GP 2020"),
      // 3631.6 m: 83 laps are 301.4 km, 84 laps 305.1 km.
      distance({"oschersleben"}, 84, "305 km rule on the 3631.6 m line"),
      gp({"sakhir"}, 57, "Bahrain GP"),
      gp({"saopaulo"}, 71, "Sao Paulo (Brazilian) GP"),
      gp({"sepang"}, 56, "Malaysian GP"),
      gp({"shanghai"}, 56, "Chinese GP"),
      gp({"silverstone"}, 52, "British GP"),
      gp({"sochi"}, 53, "Russian GP"),
      gp({"spa", "spa-francorchamps"}, 44, "Belgian GP"),
      gp({"spielberg"}, 71, "Austrian GP"),
      gp({"suzuka"}, 53, "Japanese GP"),
      // The line is the 2009-20 layout (5.554 km): 55 laps then, 58 on the shorter 5.281 km
      // layout since 2021 (58 laps of this line would be 317 km).
      gp({"yasmarina"}, 55, "Abu Dhabi GP 2009-20"),
      gp({"zandvoort"}, 72, "Dutch GP"),
  };
  return table;
}

const RaceLaps* racing_line_race_laps(const std::string& line_name) {
  std::string n = line_name;
  for (char& c : n) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const auto& entry : racing_line_race_laps()) {
    if (std::find(entry.names.begin(), entry.names.end(), n) != entry.names.end()) return &entry;
  }
  return nullptr;
}

const char* race_laps_basis_name(RaceLapsBasis basis) {
  return basis == RaceLapsBasis::kGrandPrix ? "Grand Prix" : "305 km rule";
}

}  // namespace pitwall::engine::track
