#pragma once
// The minimum-race-time problem (Duhr et al. 2023, Problem 1, eqs. 1-13, with the map in the
// epigraph form (63)-(65)) over a run of laps. Problem 3 (the MPC's shrinking horizon) is the
// same problem over laps k..N from measured states, so both are a RaceProblem.
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "engine/race/lap_time_model.hpp"

namespace pitwall::engine {

// Which map a lap uses (§VI-E, Appendix A): pit stops need an in-lap and an out-lap map.
// kOvertake: a lap with Overtake (2026 C5.2.8(ii), C5.2.10: the Overtake deploy curve and the
// recharge bonus), on its own map (variant "overtake").
enum class LapKind { kNormal, kInLap, kOutLap, kSafetyCar, kOvertake };
inline constexpr int kLapKinds = 5;
// "normal", "in_lap", "out_lap", "safety_car", "overtake"
const char* lap_kind_name(LapKind kind);

struct RaceLap {
  LapTimeModelPtr model;  // M_i of (2); required (a missing map is an InputError)
  LapKind kind = LapKind::kNormal;
  // A forced allocation (e.g. an overtake, §VI-E): the variable is fixed to this value.
  std::optional<double> fixed_fuel_j;
  std::optional<double> fixed_battery_delta_j;
};

// The car's mass after burning fuel energy fuel_j, eq. (12): m[i+1] = m[i] - ΔE_f[i] / H_lhv.
// From m[1] = m_car + m_f (13) and the fuel energy used since the start it is the mass of
// Problem 3's first lap, m[k] = m_car + m_f - E_f,measured / H_lhv.
inline double mass_after_fuel_kg(double mass_kg, double fuel_j, double h_lhv_j_per_kg) {
  return mass_kg - fuel_j / h_lhv_j_per_kg;
}

struct RaceProblem {
  std::vector<RaceLap> laps;  // N >= 1 laps, numbered first_lap, first_lap + 1, ...
  int first_lap = 1;          // 1 for Problem 1, k for Problem 3 (numbering only)

  double fuel_load_kg = 0.0;      // m_f: fuel in the tank at the race start (6), (13)
  double car_mass_kg = 0.0;       // m_car: car and driver without fuel (13)
  double h_lhv_j_per_kg = 0.0;    // H_lhv (6), (12)
  double battery_window_j = 4e6;  // usable battery energy, bounds (10)-(11)

  // States at the start of the first lap: (5)/(8) for Problem 1, the measurements for Problem 3.
  double initial_fuel_used_j = 0.0;         // E_f[first]; the mass follows from (12)-(13)
  std::optional<double> initial_battery_j;  // E_b[first]; default: full window (8)

  // Final-state requirements: E_b[N+1] >= final_battery_min_j (9) and at least
  // final_fuel_min_kg of fuel left, i.e. E_f[N+1] <= (m_f - final_fuel_min_kg) H_lhv (6).
  double final_battery_min_j = 0.0;
  double final_fuel_min_kg = 0.0;

  // Tank capacity or the rules' fuel allowance: a larger fuel load is an InputError.
  double fuel_load_max_kg = std::numeric_limits<double>::infinity();

  int lap_count() const { return static_cast<int>(laps.size()); }
  double initial_battery_or_full_j() const { return initial_battery_j.value_or(battery_window_j); }
  // m at the start of the first lap, from (12)-(13).
  double initial_mass_kg() const {
    return mass_after_fuel_kg(car_mass_kg + fuel_load_kg, initial_fuel_used_j, h_lhv_j_per_kg);
  }
  // The most fuel energy the laps may burn in total: m_f H_lhv minus the reserve, minus E_f[first].
  double fuel_budget_j() const {
    return (fuel_load_kg - final_fuel_min_kg) * h_lhv_j_per_kg - initial_fuel_used_j;
  }
};

// Throws InputError listing every problem, each naming the field (prefixed by `prefix`, e.g.
// "plan." or "mpc.") and the limit: no laps, a missing map, a fuel load, car mass or initial
// state that is not finite, not physical or outside the first lap's map range, forced
// allocations outside their map's range. A fuel load that puts the car outside the first lap's
// mass range names the exact least (or largest) fuel load that finishes; `check_fuel_load`
// false skips that check (the fuel sweep varies the fuel load and reports such points).
void validate_race_problem(const RaceProblem& problem, const std::string& prefix = {},
                           bool check_fuel_load = true);

}  // namespace pitwall::engine
