#pragma once
// The car and its power unit: every parameter of the paper's single-lap model (Duhr et al.
// 2023, eqs. 14-55), in SI units. Values, sources and estimates are documented in
// docs/model.md; the shipped car files live in data/cars/.
#include <initializer_list>
#include <string>
#include <tuple>
#include <vector>

#include "engine/model/limits.hpp"

namespace pitwall::engine {

// One half-axis of the performance envelope, eqs. (48)-(50):
//   F_max(v, m) = quadratic * v^2 + linear * v + constant * m / m_nom.
// The v^2 and v terms are aerodynamic (downforce), the constant term is the car's weight.
struct EnvelopeAxis {
  double quadratic_n_s2_per_m2 = 0.0;  // c1 / d1
  double linear_n_s_per_m = 0.0;       // c2 / d2
  double constant_n = 0.0;             // c3 / d3, at m = m_nom
};

// Active aero (2026 B7.1, C3.10.10): the factors by which Straight Mode scales the car's aero
// coefficients against Corner Mode (the car's own values): drag on cd0 (16), downforce on the
// v^2 terms of the envelope c1, d1+, d1- (48)-(50).
struct StraightMode {
  double drag_factor = 1.0;
  double downforce_factor = 1.0;
};

struct Car {
  std::string name;

  // Masses.
  double mass_car_kg = 0.0;      // car incl. driver, no fuel (eq. 13, m_car)
  double mass_nominal_kg = 0.0;  // m_nom, the mass the envelope was identified at (eq. 48)
  double fuel_tank_capacity_kg = 0.0;

  // Resistances, eqs. (16)-(19), and wheel slip (22).
  double cd0_kg_per_m = 0.0;  // aero drag coefficient, F = cd0 v^2 (N s^2/m^2)
  double cd1_kg = 0.0;        // cornering drag, F = cd1 |gamma| v^2 (gamma in 1/m)
  double c_roll = 0.0;        // rolling resistance on m g cos(theta)
  double c_s = 1.0;           // wheel-slip efficiency: wheel power = c_s (P_e + P_k)
  double gravity_mps2 = 9.81;

  // Fuel.
  double h_lhv_j_per_kg = 0.0;  // lower heating value (eq. 25)

  // Willans engine, eq. (28): P_e = eta_e(r_wg) P_f - P_e0, eta_e linear in r_wg in [0, 1]
  // (0 = waste-gate closed, 1 = fully open).
  double eta_e_wg_closed = 0.0;
  double eta_e_wg_open = 0.0;
  double p_e0_w = 0.0;

  // MGU-H, eq. (29): P_h = eta_h(r_wg) P_f <= 0 (generating). Absent on 2026-rules cars.
  bool has_mgu_h = true;
  double eta_h_wg_closed = 0.0;
  double eta_h_wg_open = 0.0;

  // Electrical losses, eqs. (30)-(33): P_dc = alpha P^2 + P.
  double alpha_k_per_w = 0.0;
  double alpha_h_per_w = 0.0;
  double alpha_b_per_w = 0.0;
  double p_aux_w = 0.0;

  // MGU-K hardware limit (mechanical, +/-); the regulation limit may be lower.
  double mgu_k_power_max_w = 0.0;

  // Performance envelope, eqs. (46)-(50).
  EnvelopeAxis lateral;   // F_lat,max: c1, c2, c3
  EnvelopeAxis traction;  // F_p,max+: d1+, d2+, d3+
  EnvelopeAxis braking;   // F_p,max-: d1-, d2-, d3- (magnitude)

  // Brake-by-wire, eqs. (51)-(55).
  double k_bb_tot = 1.0;   // rear (friction + PU) to front braking power ratio (51)
  double k_bb_fric = 1.0;  // least front-to-rear friction-brake power ratio (55)

  // Movable wings (2026 rules): present on a car that has a Straight Mode.
  bool has_straight_mode = false;
  StraightMode straight_mode;

  // Every value outside car_limit_table() and every broken relation between values, named by
  // `namer` (default: the engine's field names, SI values). Empty when the car is valid.
  std::vector<FieldProblem> problems(const FieldNamer& namer = {}) const;
};

// The car's limits, one row per field (docs/model.md, "Validation limits (car)").
inline const std::vector<LimitRow<Car>>& car_limit_table() {
  static const std::vector<LimitRow<Car>> table = {
      {{"mass_car_kg", "kg", 0.0, 5000.0, false, true, false, "car and driver without fuel (13)"},
       [](const Car& c) { return c.mass_car_kg; }},
      {{"mass_nominal_kg", "kg", 0.0, 10000.0, false, true, false,
        "the mass the envelope (48) was identified at; it divides the weight term"},
       [](const Car& c) { return c.mass_nominal_kg; }},
      {{"fuel_tank_capacity_kg", "kg", 0.0, 500.0, true, true, false, "the race's fuel load limit"},
       [](const Car& c) { return c.fuel_tank_capacity_kg; }},
      {{"gravity_mps2", "m/s^2", 9.7, 9.9, true, true, false, "on Earth, at any race track"},
       [](const Car& c) { return c.gravity_mps2; }},
      {{"cd0_kg_per_m", "kg/m", 0.0, 10.0, false, true, false, "aero drag (16) resists motion"},
       [](const Car& c) { return c.cd0_kg_per_m; }},
      {{"cd1_kg", "kg", 0.0, 1000.0, true, true, false, "cornering drag (17) resists motion"},
       [](const Car& c) { return c.cd1_kg; }},
      {{"c_roll", "1", 0.0, 0.1, true, true, false, "rolling resistance (18) resists motion"},
       [](const Car& c) { return c.c_roll; }},
      {{"c_s", "1", 1e-3, 1.0, true, true, false,
        "wheel-slip efficiency (22): some, at most all, of the PU power reaches the road"},
       [](const Car& c) { return c.c_s; }},
      {{"h_lhv_j_per_kg", "J/kg", 0.0, 150e6, false, true, false,
        "heating value of a fuel (25); hydrogen's is 120 MJ/kg"},
       [](const Car& c) { return c.h_lhv_j_per_kg; }},
      {{"p_aux_w", "W", 0.0, 50e3, true, true, false, "auxiliaries draw power from the store (33)"},
       [](const Car& c) { return c.p_aux_w; }},
      {{"eta_e_wg_closed", "1", 1e-3, 1.0, true, false, false,
        "Willans efficiency (28): the engine turns some, not all, of the fuel power into work"},
       [](const Car& c) { return c.eta_e_wg_closed; }},
      {{"eta_e_wg_open", "1", 1e-3, 1.0, true, false, false,
        "Willans efficiency (28): the engine turns some, not all, of the fuel power into work"},
       [](const Car& c) { return c.eta_e_wg_open; }},
      {{"p_e0_w", "W", 0.0, 1e6, true, true, false, "Willans friction power (28), a loss"},
       [](const Car& c) { return c.p_e0_w; }},
      {{"eta_h_wg_closed", "1", -1.0, 0.0, false, true, false,
        "the MGU-H generates, P_h <= 0 (29), from part of the fuel power"},
       [](const Car& c) { return c.eta_h_wg_closed; },
       [](const Car& c) { return c.has_mgu_h; }},
      {{"eta_h_wg_open", "1", -1.0, 0.0, false, true, false,
        "the MGU-H generates, P_h <= 0 (29), from part of the fuel power"},
       [](const Car& c) { return c.eta_h_wg_open; },
       [](const Car& c) { return c.has_mgu_h; }},
      {{"alpha_h_per_w", "1/W", 0.0, 1e-5, true, true, false, "MGU-H losses (32) are losses"},
       [](const Car& c) { return c.alpha_h_per_w; }},
      {{"alpha_k_per_w", "1/W", 0.0, 1e-5, true, true, false, "MGU-K losses (31) are losses"},
       [](const Car& c) { return c.alpha_k_per_w; }},
      {{"alpha_b_per_w", "1/W", 0.0, 1e-5, true, true, false, "battery losses (30) are losses"},
       [](const Car& c) { return c.alpha_b_per_w; }},
      {{"mgu_k_power_max_w", "W", 0.0, 2e6, true, true, false, "MGU-K hardware limit, +/-"},
       [](const Car& c) { return c.mgu_k_power_max_w; }},
      {{"lateral.quadratic_n_s2_per_m2", "N s^2/m^2", 0.0, 100.0, true, true, false,
        "downforce adds grip (48)"},
       [](const Car& c) { return c.lateral.quadratic_n_s2_per_m2; }},
      {{"lateral.linear_n_s_per_m", "N s/m", 0.0, 1e4, true, true, false,
        "the envelope (48) grows with speed; the NLP needs it positive at every speed"},
       [](const Car& c) { return c.lateral.linear_n_s_per_m; }},
      {{"lateral.constant_n", "N", 0.0, 1e6, false, true, false, "grip at standstill (48)"},
       [](const Car& c) { return c.lateral.constant_n; }},
      {{"traction.quadratic_n_s2_per_m2", "N s^2/m^2", 0.0, 100.0, true, true, false,
        "downforce adds traction (49)"},
       [](const Car& c) { return c.traction.quadratic_n_s2_per_m2; }},
      {{"traction.linear_n_s_per_m", "N s/m", 0.0, 1e4, true, true, false,
        "the envelope (49) grows with speed; the NLP needs it positive at every speed"},
       [](const Car& c) { return c.traction.linear_n_s_per_m; }},
      {{"traction.constant_n", "N", 0.0, 1e6, false, true, false, "traction at standstill (49)"},
       [](const Car& c) { return c.traction.constant_n; }},
      {{"braking.quadratic_n_s2_per_m2", "N s^2/m^2", 0.0, 100.0, true, true, false,
        "downforce adds braking force (50)"},
       [](const Car& c) { return c.braking.quadratic_n_s2_per_m2; }},
      {{"braking.linear_n_s_per_m", "N s/m", 0.0, 1e4, true, true, false,
        "the envelope (50) grows with speed; the NLP needs it positive at every speed"},
       [](const Car& c) { return c.braking.linear_n_s_per_m; }},
      {{"braking.constant_n", "N", 0.0, 1e6, false, true, false, "braking at standstill (50)"},
       [](const Car& c) { return c.braking.constant_n; }},
      {{"k_bb_tot", "1", 0.0, 10.0, false, true, false, "a ratio of braking powers (51)"},
       [](const Car& c) { return c.k_bb_tot; }},
      {{"k_bb_fric", "1", 0.0, 10.0, false, true, false, "a ratio of braking powers (55)"},
       [](const Car& c) { return c.k_bb_fric; }},
      {{"straight_mode.drag_factor", "1", 0.0, 1.0, false, true, false,
        "Straight Mode sheds drag (B7.1): some, not all, of cd0 remains"},
       [](const Car& c) { return c.straight_mode.drag_factor; },
       [](const Car& c) { return c.has_straight_mode; }},
      {{"straight_mode.downforce_factor", "1", 0.0, 1.0, true, true, false,
        "Straight Mode sheds downforce (B7.1), at most all of the aero grip terms"},
       [](const Car& c) { return c.straight_mode.downforce_factor; },
       [](const Car& c) { return c.has_straight_mode; }},
  };
  return table;
}

inline std::vector<FieldProblem> Car::problems(const FieldNamer& namer) const {
  std::vector<FieldProblem> out;
  apply_limits(car_limit_table(), *this, namer, "", out);
  // Relations between fields. Written so that a NaN (a value a reader could not read, reported
  // there) breaks none of them.
  const auto named = [&](const char* field) {
    const auto n = name_field(namer, field);
    return n ? n->name : std::string(field);
  };
  const auto add = [&](const char* field, const std::string& message, const std::string& limit) {
    if (const auto n = name_field(namer, field)) out.push_back({n->field, message, limit});
  };
  const auto num = format_limit_number;
  const auto ok = [&](std::initializer_list<const char*> fields) {
    for (const char* f : fields) {
      if (!within_limits(car_limit_table(), *this, f)) return false;
    }
    return true;
  };
  if (ok({"mass_car_kg", "mass_nominal_kg"}) &&
      (mass_nominal_kg < 0.5 * mass_car_kg || mass_nominal_kg > 2.0 * mass_car_kg)) {
    // The envelope's weight term (48) scales with m / m_nom: identified far from the car's
    // mass, it would be extrapolated.
    add("mass_nominal_kg",
        "is " + num(mass_nominal_kg) + " kg, far from the car's mass of " + num(mass_car_kg) +
            " kg",
        "0.5 x " + named("mass_car_kg") + " <= " + named("mass_nominal_kg") + " <= 2 x " +
            named("mass_car_kg"));
  }
  if (has_mgu_h) {
    // Engine and MGU-H together cannot turn more than the fuel power into work (28)-(29).
    for (const auto& [field, eta_e, eta_h] :
         {std::tuple<const char*, double, double>{"eta_h_wg_closed", eta_e_wg_closed,
                                                  eta_h_wg_closed},
          {"eta_h_wg_open", eta_e_wg_open, eta_h_wg_open}}) {
      if (ok({"eta_e_wg_closed", "eta_e_wg_open", field}) && eta_e - eta_h >= 1.0) {
        add(field, "eta_e + |eta_h| is " + num(eta_e - eta_h) + ", more than all the fuel power",
            "eta_e + |eta_h| < 1");
      }
    }
  }
  if (ok({"alpha_k_per_w", "mgu_k_power_max_w"}) && alpha_k_per_w * mgu_k_power_max_w >= 0.5) {
    // Past |P| = 1 / (2 alpha) the harvest of (31) shrinks as shaft power grows.
    add("alpha_k_per_w",
        named("alpha_k_per_w") + " x " + named("mgu_k_power_max_w") + " is " +
            num(alpha_k_per_w * mgu_k_power_max_w) +
            ": losses would grow faster than power within the machine's range",
        named("alpha_k_per_w") + " x " + named("mgu_k_power_max_w") + " < 0.5");
  }
  if (ok({"k_bb_tot", "k_bb_fric"}) && k_bb_tot * k_bb_fric > 1.0) {
    // With (52) and (55), k_tot k_fric > 1 caps friction braking at k_fric |P_k| /
    // (k_tot k_fric - 1): a few times the MGU-K power, and none without harvesting.
    add("k_bb_fric",
        named("k_bb_tot") + " x " + named("k_bb_fric") + " is " + num(k_bb_tot * k_bb_fric) +
            ": the brake balance (51), (55) would cap friction braking at a few times the "
            "MGU-K power",
        named("k_bb_tot") + " x " + named("k_bb_fric") + " <= 1");
  }
  return out;
}

}  // namespace pitwall::engine
