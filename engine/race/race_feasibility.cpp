#include "engine/race/race_feasibility.hpp"

#include <algorithm>
#include <vector>

#include "engine/race/race_bounds.hpp"

namespace pitwall::engine {

using race::fmt;
using race::fmt_kg;
using race::fmt_mj;
using race::Interval;

RaceFeasibility check_race_feasibility(const RaceProblem& p) {
  RaceFeasibility out;
  const int n = p.lap_count();
  const double h = p.h_lhv_j_per_kg;
  const double m0 = p.initial_mass_kg();
  const double e_f0 = p.initial_fuel_used_j;
  std::vector<race::LapBounds> bounds;
  bounds.reserve(n);
  for (const RaceLap& lap : p.laps) bounds.push_back(race::lap_bounds(lap, p.battery_window_j));

  auto fail = [&](std::string constraint, int lap, std::string reason) {
    out.feasible = false;
    out.constraint = std::move(constraint);
    out.lap = lap;
    out.reason = std::move(reason);
  };

  // Fuel and mass: E_f[i] reachable interval; m[i] = m0 - (E_f[i] - E_f[first]) / H (12).
  Interval ef{e_f0, e_f0};
  for (int i = 0; i < n; ++i) {
    const int lap = p.first_lap + i;
    const Interval& mr = bounds[i].mass_kg;
    const Interval from_mass{e_f0 + (m0 - mr.hi) * h, e_f0 + (m0 - mr.lo) * h};
    const Interval next{std::max(ef.lo, from_mass.lo), std::min(ef.hi, from_mass.hi)};
    if (next.empty()) {
      if (ef.lo > from_mass.hi)
        fail("map range: mass at lap " + std::to_string(lap), lap,
             "even the smallest fuel allocations the maps allow before lap " + std::to_string(lap) +
                 " take the car to " + fmt_kg(m0 - (ef.lo - e_f0) / h) +
                 ", below the lap's map mass range (min " + fmt_kg(mr.lo) + ")");
      else
        fail("map range: mass at lap " + std::to_string(lap), lap,
             "even the largest fuel allocations the maps allow before lap " + std::to_string(lap) +
                 " leave the car at " + fmt_kg(m0 - (ef.hi - e_f0) / h) +
                 ", above the lap's map mass range (max " + fmt_kg(mr.hi) + ")");
      return out;
    }
    ef = next;
    ef.lo += bounds[i].fuel_j.lo;
    ef.hi += bounds[i].fuel_j.hi;
  }
  const double cap_j = (p.fuel_load_kg - p.final_fuel_min_kg) * h;
  out.minimum_fuel_load_kg = ef.lo / h + p.final_fuel_min_kg;
  if (ef.lo > cap_j * (1.0 + 1e-12)) {
    fail("(6) fuel: E_f[N+1] <= (m_f - reserve) H_lhv", 0,
         "fuel load too small to finish: the maps' smallest fuel allocations over laps " +
             std::to_string(p.first_lap) + ".." + std::to_string(p.first_lap + n - 1) + " need " +
             fmt_kg((ef.lo - e_f0) / h) + " of fuel but only " + fmt_kg((cap_j - e_f0) / h) +
             " are available (fuel load " + fmt_kg(p.fuel_load_kg) + ", already used " +
             fmt_kg(e_f0 / h) + ", reserve " + fmt_kg(p.final_fuel_min_kg) +
             "); the least fuel load that finishes is " + fmt_kg(out.minimum_fuel_load_kg));
    return out;
  }

  // Battery: E_b[i] reachable interval within each lap's E_b,init range and the window.
  const double e_b0 = p.initial_battery_or_full_j();
  Interval eb{e_b0, e_b0};
  for (int i = 0; i < n; ++i) {
    const int lap = p.first_lap + i;
    const Interval& br = bounds[i].battery_j;
    const Interval next{std::max(eb.lo, br.lo), std::min(eb.hi, br.hi)};
    if (next.empty()) {
      fail("(10)-(11) battery energy at the start of lap " + std::to_string(lap), lap,
           "the battery energy reachable at the start of lap " + std::to_string(lap) + " is [" +
               fmt_mj(eb.lo) + ", " + fmt_mj(eb.hi) + "] but the window and the lap's map allow [" +
               fmt_mj(br.lo) + ", " + fmt_mj(br.hi) + "]");
      return out;
    }
    eb = next;
    eb.lo += bounds[i].battery_delta_j.lo;
    eb.hi += bounds[i].battery_delta_j.hi;
  }
  const Interval end{std::max(0.0, p.final_battery_min_j), p.battery_window_j};
  if (eb.hi < end.lo) {
    fail("(9) final battery: E_b[N+1] >= " + fmt_mj(end.lo), 0,
         "at most " + fmt_mj(eb.hi) +
             " of battery energy can be left after the last lap (the "
             "maps' largest charge targets), below the required " +
             fmt_mj(end.lo));
    return out;
  }
  if (eb.lo > end.hi) {
    fail("(11) final battery: E_b[N+1] <= " + fmt_mj(end.hi), 0,
         "at least " + fmt_mj(eb.lo) +
             " of battery energy is left after the last lap (the "
             "maps' smallest charge targets), above the window " +
             fmt_mj(end.hi));
    return out;
  }
  return out;
}

}  // namespace pitwall::engine
