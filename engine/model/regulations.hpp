#pragma once
// A regulation set: the limits the rules put on the power unit and the race, kept apart from
// the car so that a second rule set (2026: no MGU-H, larger MGU-K, energy-flow fuel limit) is a
// new data file plus the switches below, not a new model. Shipped sets: data/regulations/.
#include <limits>
#include <string>
#include <vector>

namespace pitwall::engine {

inline constexpr double kUnlimited = std::numeric_limits<double>::infinity();

// Where the MGU-K power limit is measured: at the shaft (2014-21, "120 kW") or at the DC side
// of the inverter (2026, "350 kW absolute DC", C5.2.7). Converted to a shaft limit through the
// loss model (31) by physics::mgu_k_deploy_limit_w / mgu_k_harvest_limit_w.
enum class PowerMeasurePoint { kMechanical, kDc };

// One point of a speed-dependent deploy limit: at v_mps the MGU-K may deploy at most p_max_w
// (measured at mgu_k_limit_point). Linear between points, flat beyond the first and last.
struct SpeedPowerPoint {
  double v_mps = 0.0;
  double p_max_w = 0.0;
};

struct Regulations {
  std::string name;

  // Fuel limit (27). Either or both may be set; the binding one is the smaller fuel power.
  double fuel_mass_flow_max_kg_per_s = kUnlimited;  // 2014-21: 100 kg/h
  double fuel_energy_flow_max_w = kUnlimited;       // 2026: 3000 MJ/h

  // MGU-K power limit (applies to deploy and harvest alike), measured at mgu_k_limit_point.
  double mgu_k_power_max_w = kUnlimited;
  bool mgu_h_allowed = true;
  PowerMeasurePoint mgu_k_limit_point = PowerMeasurePoint::kMechanical;
  // 2026 C5.2.8(i): deploy tapers to zero near top speed. Empty: no taper (2014-21).
  std::vector<SpeedPowerPoint> mgu_k_deploy_taper;

  // Energy store: usable window, max - min state of energy on track (10)-(11), (40)-(41).
  double battery_window_j = 0.0;

  // Per-lap energy limits (2014-21 Appendix 3), as DC energy through the MGU-K terminal.
  double es_to_k_max_per_lap_j = kUnlimited;  // store -> MGU-K
  double k_to_es_max_per_lap_j = kUnlimited;  // MGU-K -> store

  // Race.
  double race_fuel_max_kg = kUnlimited;  // per-race fuel allowance
  double minimum_mass_kg = 0.0;          // car incl. driver, without fuel
  double pit_lane_speed_limit_mps = 0.0;
};

// Fuel power limit P_f,max (eq. 27) for a car burning fuel of the given heating value.
inline double fuel_power_max_w(const Regulations& r, double h_lhv_j_per_kg) {
  const double from_mass = r.fuel_mass_flow_max_kg_per_s * h_lhv_j_per_kg;
  return from_mass < r.fuel_energy_flow_max_w ? from_mass : r.fuel_energy_flow_max_w;
}

}  // namespace pitwall::engine
