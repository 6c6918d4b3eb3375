#include "engine/race/race_feasibility.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "engine/race/race_bounds.hpp"

namespace pitwall::engine {

using race::fmt_kg;
using race::fmt_mj;
using race::Interval;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Round-off allowance of the fuel-load comparisons (the NLP keeps (3)-(6) to 1 mJ).
double tolerance_kg(double kg) {
  return 1e-12 * std::max(1.0, std::abs(kg));
}

std::string laps_text(int first, int last) {
  return first == last ? "lap " + std::to_string(first)
                       : "laps " + std::to_string(first) + ".." + std::to_string(last);
}

}  // namespace

std::string above_tank(const RaceProblem& p, double minimum_kg) {
  if (!(minimum_kg > p.fuel_load_max_kg)) return {};
  return ", more than the tank capacity / fuel allowance of " + fmt_kg(p.fuel_load_max_kg) +
         ": no allowed fuel load finishes";
}

bool FuelLoadRange::contains(double fuel_load_kg) const {
  if (empty()) return false;
  const double tol = tolerance_kg(fuel_load_kg);
  return fuel_load_kg >= min_kg - tol && fuel_load_kg <= max_kg + tol;
}

FuelLoadRange finishing_fuel_load_range(const RaceProblem& p) {
  FuelLoadRange out;
  const int n = p.lap_count();
  const double h = p.h_lhv_j_per_kg;
  // S_{N+1} = [reserve, inf): fuel in the tank after the last lap (6).
  double lo = std::max(0.0, p.final_fuel_min_kg), hi = kInf;
  int lo_lap = 0, hi_lap = 0;
  for (int i = n - 1; i >= 0; --i) {
    const int lap = p.first_lap + i;
    const race::LapBounds b = race::lap_bounds(p.laps[i], p.battery_window_j);
    // Before lap i's allocation: S_{i+1} + [ΔE_f,lo, ΔE_f,hi] / H (3), (4).
    lo += b.fuel_j.lo / h;
    hi += b.fuel_j.hi / h;
    // At lap i's start the car m_car + R_i must lie in the map's mass range (12).
    const double mass_lo = b.mass_kg.lo - p.car_mass_kg, mass_hi = b.mass_kg.hi - p.car_mass_kg;
    if (mass_lo > lo) {
      lo = mass_lo;
      lo_lap = lap;
    }
    if (mass_hi < hi) {
      hi = mass_hi;
      hi_lap = lap;
    }
    if (lo > hi + tolerance_kg(hi)) {
      out.empty_lap = lap;
      return out;
    }
  }
  const double used_kg = p.initial_fuel_used_j / h;  // E_f[first] (5) or the measurement
  out.min_kg = used_kg + lo;
  out.max_kg = used_kg + hi;
  out.min_lap = lo_lap;
  out.max_lap = hi_lap;
  return out;
}

std::string explain_minimum_fuel_load(const RaceProblem& p, const FuelLoadRange& range) {
  const double h = p.h_lhv_j_per_kg;
  const int last = range.min_lap > 0 ? range.min_lap - 1 : p.first_lap + p.lap_count() - 1;
  double least_j = 0.0;
  for (int lap = p.first_lap; lap <= last; ++lap)
    least_j += race::lap_bounds(p.laps[lap - p.first_lap], p.battery_window_j).fuel_j.lo;
  std::string used;
  if (p.initial_fuel_used_j > 0.0)
    used = " on top of the " + fmt_kg(p.initial_fuel_used_j / h) + " already used";
  if (range.min_lap == 0)
    return "the maps' smallest fuel allocations over " + laps_text(p.first_lap, last) + " need " +
           fmt_kg(least_j / h) + " and the reserve is " + fmt_kg(p.final_fuel_min_kg) + used;
  const double mass_lo = p.laps[range.min_lap - p.first_lap].model->ranges().mass_kg.min;
  std::string s = "the map of lap " + std::to_string(range.min_lap) + " starts at " +
                  fmt_kg(mass_lo) + ", so the car (" + fmt_kg(p.car_mass_kg) +
                  " dry) must still carry " + fmt_kg(mass_lo - p.car_mass_kg) +
                  " of fuel at its start";
  if (last >= p.first_lap)
    s += ", after the maps' smallest fuel allocations over " + laps_text(p.first_lap, last) + " (" +
         fmt_kg(least_j / h) + ")";
  return s + used;
}

RaceFeasibility check_race_feasibility(const RaceProblem& p) {
  RaceFeasibility out;
  const int n = p.lap_count();
  auto fail = [&](std::string constraint, int lap, std::string reason) {
    out.feasible = false;
    out.constraint = std::move(constraint);
    out.lap = lap;
    out.reason = std::move(reason);
  };

  // Fuel and mass: the exact range of fuel loads that finish (backward interval recursion).
  const FuelLoadRange fuel = finishing_fuel_load_range(p);
  out.minimum_fuel_load_kg = fuel.min_kg;
  out.maximum_fuel_load_kg = fuel.max_kg;
  const std::string load = "fuel_load_kg = " + fmt_kg(p.fuel_load_kg);
  if (fuel.empty()) {
    const MapRanges& r = p.laps[fuel.empty_lap - p.first_lap].model->ranges();
    fail("map range: mass at lap " + std::to_string(fuel.empty_lap), fuel.empty_lap,
         "no fuel load finishes: from the map mass range of lap " + std::to_string(fuel.empty_lap) +
             " [" + fmt_kg(r.mass_kg.min) + ", " + fmt_kg(r.mass_kg.max) +
             "] the maps' fuel ranges cannot take the car into the mass ranges of the laps "
             "after it (and leave the reserve)");
    return out;
  }
  if (p.fuel_load_kg < fuel.min_kg - tolerance_kg(fuel.min_kg)) {
    fail(fuel.min_lap == 0 ? "(6) fuel: E_f[N+1] <= (m_f - reserve) H_lhv"
                           : "map range: mass at lap " + std::to_string(fuel.min_lap),
         fuel.min_lap,
         load + " is too small to finish: " + explain_minimum_fuel_load(p, fuel) +
             "; the least fuel load that finishes is " + fmt_kg(fuel.min_kg) +
             above_tank(p, fuel.min_kg));
    return out;
  }
  if (p.fuel_load_kg > fuel.max_kg + tolerance_kg(fuel.max_kg)) {
    const MapRanges& r = p.laps[fuel.max_lap - p.first_lap].model->ranges();
    fail("map range: mass at lap " + std::to_string(fuel.max_lap), fuel.max_lap,
         load + " is too large: even the maps' largest fuel allocations before lap " +
             std::to_string(fuel.max_lap) + " leave the car above its map's mass range (max " +
             fmt_kg(r.mass_kg.max) + "); the largest fuel load that can reach it is " +
             fmt_kg(fuel.max_kg));
    return out;
  }

  // Battery: E_b[i] reachable interval within each lap's E_b,init range and the window.
  std::vector<race::LapBounds> bounds;
  bounds.reserve(n);
  for (const RaceLap& lap : p.laps) bounds.push_back(race::lap_bounds(lap, p.battery_window_j));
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
