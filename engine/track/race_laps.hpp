#pragma once
// Race laps of the public racing lines (../shared/tracks/racelines, read in place and carrying no
// data of their own), by the line's file name. A track file carries its own (Track::race_laps,
// "race_laps" in data/tracks/NAME.json); this table is for the lines and for track files without
// one whose name is a line's. Two rules, one per entry (RaceLaps::basis):
//   Grand Prix: the laps of the circuit's Formula 1 Grand Prix (Monza 53, Sakhir 57 on 5.412 km,
//     ...; Nuerburgring the 2020 Eifel GP, IMS the 2000-07 US GP, BrandsHatch the 1986 British
//     GP, YasMarina the 2009-20 Abu Dhabi GP of the line's layout). Measured on a racing line,
//     which cuts the corners and is 1-4 % shorter than the official lap, the race is about
//     290-305 km.
//   Race distance: circuits that never held a Grand Prix (MoscowRaceway, Norisring,
//     Oschersleben) take the Sporting Regulations' rule, the fewest laps that exceed 305 km,
//     on the racing line's own length.
#include <string>
#include <vector>

namespace pitwall::engine::track {

enum class RaceLapsBasis { kGrandPrix, kRaceDistance };

struct RaceLaps {
  std::vector<std::string> names;  // lower case; the first is the racing line's file name
  int laps = 0;
  RaceLapsBasis basis = RaceLapsBasis::kGrandPrix;
  std::string event;  // the Grand Prix, or the 305 km rule on the line's length
  std::string note;   // where the racing line is not the layout the laps were raced on
};

// The Sporting Regulations' race distance, 305 km; a race is the fewest laps exceeding it.
inline constexpr double kRaceDistanceM = 305000.0;

// Every racing line's entry, in the order of the lines' names.
const std::vector<RaceLaps>& racing_line_race_laps();
// The entry of a line's name, case-insensitively (with the alias "spa-francorchamps" = "spa");
// nullptr when unknown.
const RaceLaps* racing_line_race_laps(const std::string& line_name);
// "Grand Prix" or "305 km rule".
const char* race_laps_basis_name(RaceLapsBasis basis);

}  // namespace pitwall::engine::track
