#pragma once
// A regulation set: the limits the rules put on the power unit and the race, kept apart from
// the car so that a second rule set (2026: no MGU-H, larger MGU-K, energy-flow fuel limit) is a
// new data file plus the switches below, not a new model. Shipped sets: data/regulations/.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "engine/model/limits.hpp"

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

  // Every value outside regulations_limit_table() / deploy_taper_limit_table() and every broken
  // relation, named by `namer` (default: the engine's names, SI values). Empty when valid.
  std::vector<FieldProblem> problems(const FieldNamer& namer = {}) const;
};

// The regulation set's limits, one row per field (docs/model.md, "Regulations"); kUnlimited is
// allowed where a rule may be absent.
inline const std::vector<LimitRow<Regulations>>& regulations_limit_table() {
  static const std::vector<LimitRow<Regulations>> table = {
      {{"fuel_mass_flow_max_kg_per_s", "kg/s", 0.0, 1000.0 / 3600.0, false, true, true,
        "fuel-flow limit (27); 2014-21: 100 kg/h"},
       [](const Regulations& r) { return r.fuel_mass_flow_max_kg_per_s; }},
      {{"fuel_energy_flow_max_w", "W", 0.0, 1e5 * 1e6 / 3600.0, false, true, true,
        "fuel energy-flow limit (27); 2026: 3000 MJ/h"},
       [](const Regulations& r) { return r.fuel_energy_flow_max_w; }},
      {{"mgu_k_power_max_w", "W", 0.0, 2e6, true, true, true,
        "MGU-K power limit, deploy and harvest"},
       [](const Regulations& r) { return r.mgu_k_power_max_w; }},
      {{"battery_window_j", "J", 0.0, 100e6, false, true, false,
        "usable state-of-energy window of the store (10)-(11), (40)-(41)"},
       [](const Regulations& r) { return r.battery_window_j; }},
      {{"es_to_k_max_per_lap_j", "J", 0.0, 100e6, true, true, true,
        "per-lap DC energy store -> MGU-K"},
       [](const Regulations& r) { return r.es_to_k_max_per_lap_j; }},
      {{"k_to_es_max_per_lap_j", "J", 0.0, 100e6, true, true, true,
        "per-lap DC energy MGU-K -> store"},
       [](const Regulations& r) { return r.k_to_es_max_per_lap_j; }},
      {{"race_fuel_max_kg", "kg", 0.0, 500.0, false, true, true, "per-race fuel allowance (5)"},
       [](const Regulations& r) { return r.race_fuel_max_kg; }},
      {{"minimum_mass_kg", "kg", 0.0, 5000.0, false, true, false, "car and driver without fuel"},
       [](const Regulations& r) { return r.minimum_mass_kg; }},
      {{"pit_lane_speed_limit_mps", "m/s", 0.0, 400.0 / 3.6, false, true, false,
        "pit-lane speed limit (70)-(71)"},
       [](const Regulations& r) { return r.pit_lane_speed_limit_mps; }},
  };
  return table;
}

// The limits of one point of the deploy taper (C5.2.8(i)).
inline const std::vector<LimitRow<SpeedPowerPoint>>& deploy_taper_limit_table() {
  static const std::vector<LimitRow<SpeedPowerPoint>> table = {
      {{"v_mps", "m/s", 0.0, 500.0 / 3.6, false, true, false, "a speed the car can reach"},
       [](const SpeedPowerPoint& p) { return p.v_mps; }},
      {{"p_max_w", "W", 0.0, 2e6, true, true, false, "a deploy limit, as mgu_k_power_max_w"},
       [](const SpeedPowerPoint& p) { return p.p_max_w; }},
  };
  return table;
}

// "mgu_k_deploy_taper[i]." : the engine's name of the taper's point i, prefix of its fields.
inline std::string deploy_taper_point_field(std::size_t i) {
  std::string s = "mgu_k_deploy_taper[";
  s += std::to_string(i);
  s += "].";
  return s;
}

inline std::vector<FieldProblem> Regulations::problems(const FieldNamer& namer) const {
  std::vector<FieldProblem> out;
  apply_limits(regulations_limit_table(), *this, namer, "", out);
  if (fuel_mass_flow_max_kg_per_s == kUnlimited && fuel_energy_flow_max_w == kUnlimited) {
    // (27) needs a finite P_f,max: without one the engine power is unbounded.
    const auto other = name_field(namer, "fuel_energy_flow_max_w");
    if (const auto n = name_field(namer, "fuel_mass_flow_max_kg_per_s")) {
      out.push_back({n->field,
                     "and " + (other ? other->name : std::string("fuel_energy_flow_max_w")) +
                         " are both unlimited: engine power would be unbounded",
                     "at least one fuel-flow limit"});
    }
  }
  for (std::size_t i = 0; i < mgu_k_deploy_taper.size(); ++i) {
    const std::string prefix = deploy_taper_point_field(i);
    apply_limits(deploy_taper_limit_table(), mgu_k_deploy_taper[i], namer, prefix, out);
    // Linear between points of increasing speed (physics::deploy_taper_limit_w).
    const auto& points = deploy_taper_limit_table();
    if (i > 0 && within_limits(points, mgu_k_deploy_taper[i], "v_mps") &&
        within_limits(points, mgu_k_deploy_taper[i - 1], "v_mps") &&
        !(mgu_k_deploy_taper[i].v_mps > mgu_k_deploy_taper[i - 1].v_mps)) {
      if (const auto n = name_field(namer, prefix + "v_mps")) {
        out.push_back({n->field,
                       "is " + format_limit_number(mgu_k_deploy_taper[i].v_mps * n->scale) +
                           ", not above the previous point's speed",
                       "increasing " + n->name});
      }
    }
  }
  return out;
}

// Fuel power limit P_f,max (eq. 27) for a car burning fuel of the given heating value.
inline double fuel_power_max_w(const Regulations& r, double h_lhv_j_per_kg) {
  const double from_mass = r.fuel_mass_flow_max_kg_per_s * h_lhv_j_per_kg;
  return from_mass < r.fuel_energy_flow_max_w ? from_mass : r.fuel_energy_flow_max_w;
}

}  // namespace pitwall::engine
