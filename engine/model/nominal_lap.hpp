#pragma once
// The nominal lap of the paper's §V, around which the lap-time map's data is generated and which
// a lap takes when its parameters are not given: the race fuel spread evenly over the race,
//   ΔE_f = race fuel x H_lhv / N,  ΔE_b = 0,  m = m_car + race fuel / 2,  E_b,init = 2 MJ.
// The race fuel is the rules' allowance, or the tank capacity when the rules set none or the
// tank is smaller; it is also the largest fuel load a race may start with (6), (13).
#include <limits>

#include "engine/model/car.hpp"
#include "engine/model/regulations.hpp"

namespace pitwall::engine {

enum class RaceFuelSource { kAllowance, kTank };

// "race fuel allowance" or "tank capacity".
inline const char* race_fuel_source_name(RaceFuelSource source) {
  return source == RaceFuelSource::kAllowance ? "race fuel allowance" : "tank capacity";
}

struct NominalLap {
  int race_laps = 0;  // N; 0: unknown, and fuel_j is NaN
  double race_fuel_kg = 0.0;
  RaceFuelSource race_fuel_source = RaceFuelSource::kAllowance;
  double fuel_j = 0.0;
  double battery_delta_j = 0.0;
  double mass_kg = 0.0;
  double battery_init_j = 2e6;
};

inline NominalLap nominal_lap(const Car& car, const Regulations& rules, int race_laps) {
  NominalLap nom;
  nom.race_laps = race_laps;
  const bool allowance = rules.race_fuel_max_kg <= car.fuel_tank_capacity_kg;
  nom.race_fuel_kg = allowance ? rules.race_fuel_max_kg : car.fuel_tank_capacity_kg;
  nom.race_fuel_source = allowance ? RaceFuelSource::kAllowance : RaceFuelSource::kTank;
  nom.fuel_j = race_laps > 0 ? nom.race_fuel_kg * car.h_lhv_j_per_kg / race_laps
                             : std::numeric_limits<double>::quiet_NaN();
  nom.mass_kg = car.mass_car_kg + 0.5 * nom.race_fuel_kg;
  return nom;
}

}  // namespace pitwall::engine
