#pragma once
// Test and benchmark fixtures for the lap solver: the public 2014-21 car and rules built
// directly in C++ (values from ../shared/reference/car-f1-2021.md), the Sakhir racing line as
// a Track (parsed by engine/track from the shared public file, never copied into the repo),
// and synthetic tracks with known answers.
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "engine/lap/lap_problem.hpp"
#include "engine/track/line_track.hpp"
#include "engine/track/raceline.hpp"
#include "tests/support/text.hpp"

namespace pitwall::lap_fixtures {

using engine::Car;
using engine::LapProblem;
using engine::Regulations;
using engine::Track;

inline constexpr double kLhvJPerKg = 43.44e6;
inline constexpr double kNominalFuelJ = 110.0 * kLhvJPerKg / 57.0;  // 83.83 MJ per lap
inline constexpr double kNominalMassKg = 807.0;
inline constexpr double kNominalBatteryInitJ = 2e6;

// car-f1-2021.md, with the brake balance k_bb_tot = 0.75 (rear/front, eq. 51) and
// k_bb_fric = 1.0 (front >= rear friction, eq. 55): their product is below 1, so (52) and (55)
// do not cap friction braking.
inline Car f1_2021_car() {
  Car c;
  c.name = "f1-2021 (public figures)";
  c.mass_car_kg = 752.0;
  c.mass_nominal_kg = 800.0;
  c.fuel_tank_capacity_kg = 110.0;
  c.cd0_kg_per_m = 0.92;
  c.cd1_kg = 40.0;
  c.c_roll = 0.015;
  c.c_s = 0.95;
  c.gravity_mps2 = 9.81;
  c.h_lhv_j_per_kg = kLhvJPerKg;
  c.eta_e_wg_closed = 0.4890;
  c.eta_e_wg_open = 0.5097;
  c.p_e0_w = 40e3;
  c.has_mgu_h = true;
  c.eta_h_wg_closed = -0.0497;
  c.eta_h_wg_open = 0.0;
  c.alpha_k_per_w = 4.2e-7;
  c.alpha_h_per_w = 8.0e-7;
  c.alpha_b_per_w = 2.5e-7;
  c.p_aux_w = 1500.0;
  c.mgu_k_power_max_w = 120e3;
  c.lateral = {2.68, 50.4, 14126.0};
  c.traction = {1.8, 0.0, 9300.0};
  c.braking = {2.32, 0.0, 14126.0};
  c.k_bb_tot = 0.75;
  c.k_bb_fric = 1.0;
  return c;
}

inline Regulations f1_2021_rules() {
  Regulations r;
  r.name = "f1-2014-2021";
  r.fuel_mass_flow_max_kg_per_s = 100.0 / 3600.0;
  r.mgu_k_power_max_w = 120e3;
  r.mgu_h_allowed = true;
  r.battery_window_j = 4e6;
  r.es_to_k_max_per_lap_j = 4e6;
  r.k_to_es_max_per_lap_j = 2e6;
  r.race_fuel_max_kg = 110.0;
  r.minimum_mass_kg = 752.0;
  r.pit_lane_speed_limit_mps = 80.0 / 3.6;
  return r;
}

// The public Sakhir racing line (TUMFTM, LGPL) sampled at step_m, read in place from the shared
// directory. Pit lane: entry 400 m before the line, exit 300 m after it (an estimate; the public
// file has no pit-lane geometry).
inline Track sakhir_track(double step_m, const std::string& shared_dir = PITWALL_SHARED_DIR) {
  const std::string path = shared_dir + "/tracks/racelines/Sakhir.csv";
  const auto line = engine::track::parse_raceline_csv(testing::read_file(path), path);
  engine::track::LineTrackOptions o;
  o.step_m = step_m;
  const auto length = engine::track::closed_arc_length(line.x_m, line.y_m).length_m;
  o.pit_entry_m = length - 400.0;
  o.pit_exit_m = 300.0;
  return engine::track::track_from_line(line, "Sakhir", o);
}

// A flat circle of radius r_m sampled with n points.
inline Track circle_track(double radius_m, int n) {
  Track t;
  t.name = "circle";
  t.length_m = 2.0 * std::numbers::pi * radius_m;
  t.step_m = t.length_m / n;
  for (int i = 0; i < n; ++i) {
    t.s_m.push_back(i * t.step_m);
    t.curvature_per_m.push_back(1.0 / radius_m);
    t.slope_rad.push_back(0.0);
  }
  return t;
}

// A small "oval": two straights joined by two half circles, sampled at step_m (n rounded).
inline Track oval_track(double straight_m, double radius_m, double step_m) {
  const double arc = std::numbers::pi * radius_m;
  const double length = 2.0 * (straight_m + arc);
  const int n = static_cast<int>(std::lround(length / step_m));
  Track t;
  t.name = "oval";
  t.length_m = length;
  t.step_m = length / n;
  for (int i = 0; i < n; ++i) {
    const double s = i * t.step_m;
    const double u = std::fmod(s, straight_m + arc);
    t.s_m.push_back(s);
    t.curvature_per_m.push_back(u < straight_m ? 0.0 : 1.0 / radius_m);
    t.slope_rad.push_back(0.0);
  }
  t.pit_entry_m = length - 0.5 * straight_m;
  t.pit_exit_m = 0.5 * straight_m;
  return t;
}

// The nominal Bahrain lap of the benchmark: race fuel / 57 laps, Delta E_b = 0, 807 kg,
// E_b,init = 2 MJ.
inline LapProblem nominal_problem(Track track) {
  LapProblem p;
  p.track = std::move(track);
  p.car = f1_2021_car();
  p.rules = f1_2021_rules();
  p.fuel_j = kNominalFuelJ;
  p.battery_delta_j = 0.0;
  p.mass_kg = kNominalMassKg;
  p.battery_init_j = kNominalBatteryInitJ;
  return p;
}

}  // namespace pitwall::lap_fixtures
