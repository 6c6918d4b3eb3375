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
  // 2026 C5.2.8(ii): the Overtake curve, which replaces mgu_k_deploy_taper on a lap with Overtake
  // (LapProblem::overtake). Empty: the rules have no Overtake (2014-21).
  std::vector<SpeedPowerPoint> mgu_k_overtake_taper;
  // 2026 C5.12.4 ("superclip"): at full throttle the MGU-K harvests at most this, measured at
  // mgu_k_limit_point (250 kW; 350 kW from the Miami package). kUnlimited: no such rule.
  double mgu_k_full_throttle_harvest_max_w = kUnlimited;

  // Energy store: usable window, max - min state of energy on track (10)-(11), (40)-(41).
  double battery_window_j = 0.0;

  // Per-lap energy limits (2014-21 Appendix 3), as DC energy through the MGU-K terminal.
  double es_to_k_max_per_lap_j = kUnlimited;  // store -> MGU-K
  double k_to_es_max_per_lap_j = kUnlimited;  // MGU-K -> store
  // B7.2 / C5.2.10: on a lap with Overtake the MGU-K -> store limit rises by this (0.5 MJ).
  double overtake_recharge_bonus_j = 0.0;

  // B7.1, C3.10.10: the wings move between Corner Mode and Straight Mode in the FIA's
  // activation zones (Track::straight_mode_zones), on every lap, for every car.
  bool active_aero = false;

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
      {{"mgu_k_full_throttle_harvest_max_w", "W", 0.0, 2e6, true, true, true,
        "MGU-K harvest at full throttle (C5.12.4), as mgu_k_power_max_w"},
       [](const Regulations& r) { return r.mgu_k_full_throttle_harvest_max_w; }},
      {{"overtake_recharge_bonus_j", "J", 0.0, 100e6, true, true, false,
        "extra MGU-K -> store energy on a lap with Overtake (C5.2.10)"},
       [](const Regulations& r) { return r.overtake_recharge_bonus_j; }},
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

// "mgu_k_deploy_taper[i]." : the engine's name of the taper's point i, prefix of its fields;
// with `taper` = "mgu_k_overtake_taper", of the Overtake curve's.
inline std::string deploy_taper_point_field(std::size_t i,
                                            const char* taper = "mgu_k_deploy_taper") {
  std::string s = taper;
  s += "[";
  s += std::to_string(i);
  s += "].";
  return s;
}

// The ranges of a speed-power table's points and its increasing speeds, named as `taper`.
inline void apply_taper_limits(const std::vector<SpeedPowerPoint>& taper, const char* name,
                               const FieldNamer& namer, std::vector<FieldProblem>& out) {
  const auto& points = deploy_taper_limit_table();
  for (std::size_t i = 0; i < taper.size(); ++i) {
    const std::string prefix = deploy_taper_point_field(i, name);
    apply_limits(points, taper[i], namer, prefix, out);
    // Linear between points of increasing speed (physics::deploy_taper_limit_w).
    if (i > 0 && within_limits(points, taper[i], "v_mps") &&
        within_limits(points, taper[i - 1], "v_mps") && !(taper[i].v_mps > taper[i - 1].v_mps)) {
      if (const auto n = name_field(namer, prefix + "v_mps")) {
        out.push_back({n->field,
                       "is " + format_limit_number(taper[i].v_mps * n->scale) +
                           ", not above the previous point's speed",
                       "increasing " + n->name});
      }
    }
  }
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
  apply_taper_limits(mgu_k_deploy_taper, "mgu_k_deploy_taper", namer, out);
  apply_taper_limits(mgu_k_overtake_taper, "mgu_k_overtake_taper", namer, out);
  return out;
}

// The deploy limit of a lap (C5.2.8): the Overtake curve (ii) on a lap with Overtake, the
// normal taper (i) otherwise.
inline const std::vector<SpeedPowerPoint>& deploy_taper_of_lap(const Regulations& r,
                                                               bool overtake) {
  return overtake ? r.mgu_k_overtake_taper : r.mgu_k_deploy_taper;
}

// The MGU-K -> store limit of a lap (C5.2.10): raised by the Overtake bonus on an Overtake lap.
inline double recharge_max_of_lap_j(const Regulations& r, bool overtake) {
  return overtake ? r.k_to_es_max_per_lap_j + r.overtake_recharge_bonus_j : r.k_to_es_max_per_lap_j;
}

// Fuel power limit P_f,max (eq. 27) for a car burning fuel of the given heating value.
inline double fuel_power_max_w(const Regulations& r, double h_lhv_j_per_kg) {
  const double from_mass = r.fuel_mass_flow_max_kg_per_s * h_lhv_j_per_kg;
  return from_mass < r.fuel_energy_flow_max_w ? from_mass : r.fuel_energy_flow_max_w;
}

}  // namespace pitwall::engine
