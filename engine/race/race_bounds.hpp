#pragma once
// The box every lap's variables live in: the map's data ranges (ANNs interpolate, they do not
// extrapolate, §V), the physical bounds (4), (10)-(11) and forced allocations. Shared by the
// feasibility check and the NLP so that both see the same limits.
#include <string>

#include "engine/race/race_problem.hpp"

namespace pitwall::engine::race {

struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  bool empty() const { return lo > hi; }
};

struct LapBounds {
  Interval fuel_j;           // ΔE_f: map range ∩ [0, inf) (4), or the forced value
  Interval battery_delta_j;  // ΔE_b: map range, or the forced value
  Interval mass_kg;          // m at the lap's start: map range
  Interval battery_j;        // E_b at the lap's start: map range ∩ [0, window] (10)-(11)
};

LapBounds lap_bounds(const RaceLap& lap, double battery_window_j);

// Energies and masses in messages, to 5 significant digits.
std::string fmt_mj(double j);   // "1.234 MJ"
std::string fmt_kg(double kg);  // "1.234 kg"
// "[lo, hi]" + suffix, built by appending (GCC 12 warns falsely on "[" + std::string at -O3).
std::string interval(const std::string& lo, const std::string& hi, const std::string& suffix = {});

}  // namespace pitwall::engine::race
