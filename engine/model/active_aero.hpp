#pragma once
// Active aero (2026 B7.1, C3.10.10): where along the lap the wings are in Straight Mode. One
// schedule for every lap model, the lap NLP (engine/lap) and the QSS lap (engine/qss).
#include <cstddef>
#include <vector>

#include "engine/model/car.hpp"
#include "engine/model/regulations.hpp"
#include "engine/model/track.hpp"

namespace pitwall::engine {

// Per interval i = [s_i, s_i + step]: true where the car runs Straight Mode, under rules with
// active aero, for a car with a Straight Mode, on the intervals whose midpoint lies in one of the
// track's activation zones. All false otherwise (Corner Mode: the car's own aero).
inline std::vector<bool> straight_mode_intervals(const Track& t, const Car& car,
                                                 const Regulations& rules) {
  std::vector<bool> straight(t.size(), false);
  if (!(rules.active_aero && car.has_straight_mode)) return straight;
  for (std::size_t i = 0; i < t.size(); ++i)
    straight[i] = t.in_straight_mode_zone(t.s_m[i] + 0.5 * t.step_m);
  return straight;
}

}  // namespace pitwall::engine
