#pragma once
// The lap NLP's functions of one interval, in Ipopt's scaled variables: each "piece" is a
// small function of a few of the interval's local variables that adds to one objective or
// constraint row. Written once, templated on the scalar type (double for values, Dual2<K> for
// the exact gradient and Hessian, Dual2<1> in the mass for dT/dm).
//
// Variables (docs/lap-solver.md, "Formulation"): at each node the squared speed y = v^2 (in
// units of sc.v2); on each interval the controls as energies per metre, f = P / v_mean (in
// units of sc.f_n): fuel through the closed waste-gate f_a >= 0 and through the open one
// f_w >= 0 (so P_f = (f_a + f_w) v_mean, w = r_wg P_f = f_w v_mean), MGU-K deploy f_k+ >= 0 and
// harvest f_k- <= 0, and the total friction brake force f_b = (P_brk,f + P_brk,r) / v_mean >= 0
// (split between the axles by the brake balance, lap_model.hpp). Powers are P = f v_mean;
// every power-unit expression is evaluated by the shared model functions on those powers.
#include <array>

#include "engine/lap/lap_families.hpp"
#include "engine/lap/lap_model.hpp"

namespace pitwall::engine::lap {

struct Scales {
  double v2 = 1000.0;  // squared speed, m^2/s^2
  double f_n = 1e4;    // energy per metre, N
  double e_j = 1e6;    // energy, J
};

// The interval's local variables: squared node speeds at both ends, then its controls; kYm the
// squared speed of node i-1; kEb0, kEb1 the battery energy states of its nodes (node states
// only; the last interval has no kEb1: E_b(S) is fixed by (39)).
enum Local : int { kY0, kY1, kFa, kFw, kFkp, kFkm, kFb, kYm, kEb0, kEb1, kLocalCount };

// How the NLP evaluates a piece and its derivatives (lap_nlp.cpp); each piece has exactly one.
enum class PieceKind {
  kLinear,       // constant gradient: value and coefficients taken once, at 0
  kQuadratic,    // constant Hessian, taken once; gradient coef + H x
  kOfSpeeds,     // a function of the interval's node speeds (shared per interval)
  kOfForce,      // ... and of its propulsive force F_p (shared per interval)
  kOfForces,     // ... and of the previous interval's force law at its node
  kThroughMean,  // of v_mean and controls: of_mean differentiated in (v_mean, u)
};
// The objective's pieces name this instead of a family.
inline constexpr Family kObjective = Family::kCount;

struct PieceContext {
  const Car* car = nullptr;  // the effective car (MGU-H off if the rules forbid it)
  BrakeBalance bb;
  Scales sc;
  double fuel_power_max_w = 0.0;  // (27)
  double deploy_max_w = 0.0;      // MGU-K shaft limits
  double harvest_max_w = 0.0;
  double mgu_k_split_weight = 0.0;          // penalty weight of P_k+ P_k- (0: term absent)
  double control_regularization = 0.0;      // weight of the controls' squares, s per (sc.f_n)^2
  physics::SmoothDeployTaper deploy_taper;  // the lap's (normal or Overtake); empty: none
  // C5.12.4 (FullThrottleHarvestPiece): the harvest limits at full throttle and at zero fuel
  // power, at the rules' measuring point (PowerLimits).
  double full_throttle_harvest_w = 0.0;
  double harvest_max_measured_w = 0.0;
  bool harvest_measured_at_dc = false;
};

// Node speeds and the interval's mean speed v_mean = (v0 + v1) / 2 = ds / dt.
template <typename T>
struct Speeds {
  T v0, v1, mean;
};
template <typename T>
Speeds<T> speeds(const T& y0, const T& y1, const PieceContext& c) {
  Speeds<T> s{sqrt(c.sc.v2 * y0), sqrt(c.sc.v2 * y1), T(0.0)};
  s.mean = 0.5 * (s.v0 + s.v1);
  return s;
}

// The pieces of the node speeds alone are written as functions of the interval's speeds
// (of_speeds) and, where they use it, of its propulsive force F_p (of_force, of_forces): eval
// composes them, and the NLP evaluates the speeds and F_p of each interval once and shares them
// between the pieces (lap_nlp.cpp), the same expressions in the same order.

// Objective: interval time dt (14), seconds.
struct TimePiece {
  static constexpr PieceKind kKind = PieceKind::kOfSpeeds;
  static constexpr Family kFamily = kObjective;
  static constexpr int K = 2;
  static constexpr std::array<int, K> locals{kY0, kY1};
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext& c, const IntervalGeometry& g,
                const M&) {
    return of_speeds(speeds(x[0], x[1], c), g);
  }
  template <typename T>
  static T of_speeds(const Speeds<T>& s, const IntervalGeometry& g) {
    return interval_time_s(s.v0, s.v1, g.ds_m);
  }
};

// Longitudinal dynamics (15)-(24) per metre: P_p / v_mean = F_p, split into a part of the
// speeds (this one: -F_p and the engine drag -c_s P_e0 / v_mean of (28)) and a linear part of
// the controls (ControlForcePiece), in units of sc.f_n.
struct KineticForcePiece {
  static constexpr PieceKind kKind = PieceKind::kOfForce;
  static constexpr Family kFamily = Family::kPower;
  static constexpr int K = 2;
  static constexpr std::array<int, K> locals{kY0, kY1};
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext& c, const IntervalGeometry& g,
                const M& m) {
    const auto s = speeds(x[0], x[1], c);
    return of_force(propulsive_force_n(*c.car, g, s.v0, s.v1, m), s, c, g, m);
  }
  template <typename T, typename M>
  static T of_force(const T& f_p, const Speeds<T>& s, const PieceContext& c,
                    const IntervalGeometry&, const M&) {
    const Car& car = *c.car;
    return (f_p + car.c_s * car.p_e0_w / s.mean) * (-1.0 / c.sc.f_n);
  }
};

// The controls' part: P_p / v_mean + c_s P_e0 / v_mean, i.e. (22) + (24) with (28) in flow form
// evaluated on the per-metre controls (the expression is linear in the powers apart from the
// constant -P_e0, which the kinetic piece carries).
struct ControlForcePiece {
  static constexpr PieceKind kKind = PieceKind::kLinear;
  static constexpr Family kFamily = Family::kPower;
  static constexpr int K = 5;
  static constexpr std::array<int, K> locals{kFa, kFw, kFkp, kFkm, kFb};
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext& c, const IntervalGeometry&,
                const M&) {
    const Car& car = *c.car;
    return propulsive_power_w(car, x[0] + x[1], x[1], x[2], x[3], x[4]) + car.c_s * car.p_e0_w;
  }
};

// (43)-(47), second-order accurate and checked where the speed is (docs/lap-solver.md,
// "Grip"): on each interval, its force at its mean speed against the envelope there; ...
struct IntervalGripPiece {
  static constexpr PieceKind kKind = PieceKind::kOfForce;
  static constexpr Family kFamily = Family::kIntervalGrip;
  static constexpr int K = 2;
  static constexpr std::array<int, K> locals{kY0, kY1};
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext& c, const IntervalGeometry& g,
                const M& m) {
    const auto s = speeds(x[0], x[1], c);
    return of_force(propulsive_force_n(*c.car, g, s.v0, s.v1, m), s, c, g, m);
  }
  template <typename T, typename M>
  static T of_force(const T& f_p, const Speeds<T>& s, const PieceContext& c,
                    const IntervalGeometry& g, const M& m) {
    return grip_usage(*c.car, f_p, s.mean, g.mean_curvature_per_m(), m, g.downforce_factor);
  }
};
// ... and at each node, the mean of the two adjacent intervals' forces at the node's speed and
// curvature (the force a continuous profile has there, to second order).
struct NodeGripPiece {
  static constexpr PieceKind kKind = PieceKind::kOfForces;
  static constexpr Family kFamily = Family::kNodeGrip;
  static constexpr int K = 3;
  static constexpr std::array<int, K> locals{kYm, kY0, kY1};
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext& c, const IntervalGeometry& g,
                const M& m) {
    const T vm = sqrt(c.sc.v2 * x[0]), v0 = sqrt(c.sc.v2 * x[1]), v1 = sqrt(c.sc.v2 * x[2]);
    return of_forces(propulsive_force_n(*c.car, g.previous(), vm, v0, m),
                     propulsive_force_n(*c.car, g, v0, v1, m), v0, c, g, m);
  }
  // f_prev: the previous interval's force law at (v_m, v0); f_here: this interval's F_p.
  template <typename T, typename M>
  static T of_forces(const T& f_prev, const T& f_here, const T& v0, const PieceContext& c,
                     const IntervalGeometry& g, const M& m) {
    const T f_node = 0.5 * (f_prev + f_here);
    return grip_usage(*c.car, f_node, v0, g.curvature0_per_m, m, g.downforce0_factor);
  }
};

// Pieces marked kThroughMean depend on the node speeds only through v_mean: eval is
// of_mean(v_mean, the other locals) with v_mean from speeds(), so that the NLP can differentiate
// of_mean in (v_mean, controls), one input fewer and no square roots, and apply the chain rule
// through v_mean(y0, y1) once per interval (lap_nlp.cpp). The locals start with kY0, kY1.
template <typename P, typename T>
std::array<T, P::K - 2> controls_of(const std::array<T, P::K>& x) {
  std::array<T, P::K - 2> u;
  for (int k = 0; k < P::K - 2; ++k) u[k] = x[k + 2];
  return u;
}

// Fuel power (27): f_a + f_w - P_f,max / v_mean <= 0.
struct FuelPowerPiece {
  static constexpr PieceKind kKind = PieceKind::kThroughMean;
  static constexpr Family kFamily = Family::kFuelPower;
  static constexpr int K = 4;
  static constexpr std::array<int, K> locals{kY0, kY1, kFa, kFw};
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext& c, const IntervalGeometry& g,
                const M&) {
    return of_mean(speeds(x[0], x[1], c).mean, controls_of<FuelPowerPiece>(x), c, g);
  }
  template <typename T>
  static T of_mean(const T& mean, const std::array<T, K - 2>& u, const PieceContext& c,
                   const IntervalGeometry&) {
    return u[0] + u[1] - (c.fuel_power_max_w / c.sc.f_n) / mean;
  }
};
// MGU-K power limits. 1 deploy: f_k+ - P_max / v_mean <= 0; 2 harvest: -f_k- - P_max / v_mean
// <= 0; 3 both in one row when the two limits are equal: f_k+ - f_k- - P_max / v_mean <= 0
// (the same set wherever one of them is 0, which the split penalty makes so; one inequality
// and its slack fewer per interval in Ipopt's KKT system).
template <int Which>
struct MguKPowerPiece {
  static constexpr PieceKind kKind = PieceKind::kThroughMean;
  static constexpr Family kFamily = Which == 1   ? Family::kDeployPower
                                    : Which == 2 ? Family::kHarvestPower
                                                 : Family::kMguKPower;
  static constexpr int K = Which == 3 ? 4 : 3;
  static constexpr std::array<int, K> locals = [] {
    if constexpr (Which == 3)
      return std::array<int, 4>{kY0, kY1, kFkp, kFkm};
    else
      return std::array<int, 3>{kY0, kY1, Which == 1 ? kFkp : kFkm};
  }();
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext& c, const IntervalGeometry& g,
                const M&) {
    return of_mean(speeds(x[0], x[1], c).mean, controls_of<MguKPowerPiece>(x), c, g);
  }
  template <typename T>
  static T of_mean(const T& mean, const std::array<T, K - 2>& u, const PieceContext& c,
                   const IntervalGeometry&) {
    const double p_max = Which == 2 ? c.harvest_max_w : c.deploy_max_w;
    T f;
    if constexpr (Which == 3)
      f = u[0] - u[1];
    else
      f = Which == 2 ? -u[0] : u[0];
    return f - (p_max / c.sc.f_n) / mean;
  }
};

// The power unit's rear-axle power beyond the engine drag, u / v_mean (lap_model.hpp): the
// expression is homogeneous linear in the powers, so it applies to the per-metre controls.
template <typename T>
T pu_rear_force(const std::array<T, 5>& x, const PieceContext& c) {
  return pu_rear_power_w(*c.car, x[0] + x[1], x[1], x[2], x[3]);
}

// (23) for the rear brake while braking: P_brk,r = (u + k_tot B) / (1 + k_tot) >= 0.
struct RearBrakePiece {
  static constexpr PieceKind kKind = PieceKind::kLinear;
  static constexpr Family kFamily = Family::kRearBrake;
  static constexpr int K = 5;
  static constexpr std::array<int, K> locals{kFa, kFw, kFkp, kFkm, kFb};
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext& c, const IntervalGeometry&,
                const M&) {
    return rear_brake_power_w(c.bb, pu_rear_force(x, c), x[4]);
  }
};

// (55) while braking: P_brk,f - k_fric P_brk,r >= 0, linear in the per-metre controls. Only
// intervals the solver classifies as braking get the bound (lap_solver.cpp, "brake phases");
// elsewhere the row is inactive and the brakes are fixed at 0 or left free.
struct BrakeBalancePiece {
  static constexpr PieceKind kKind = PieceKind::kLinear;
  static constexpr Family kFamily = Family::kBrakeBalance;
  static constexpr int K = 5;
  static constexpr std::array<int, K> locals{kFa, kFw, kFkp, kFkm, kFb};
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext& c, const IntervalGeometry&,
                const M&) {
    const T u = pu_rear_force(x, c);
    return front_brake_power_w(c.bb, u, x[4]) - c.bb.k_fric * rear_brake_power_w(c.bb, u, x[4]);
  }
};

// Objective: exact penalty of the MGU-K split complementarity P_k+ P_k- = 0 (one machine
// cannot deploy and harvest at once), seconds per (sc.f_n)^2 per interval. The product is >= 0
// on the feasible set and only matters where wasting battery energy would pay. Plus a small
// Tikhonov term on the controls, which makes the optimum unique where the lap time alone does
// not fix it (e.g. where surplus fuel is burned against the brakes): docs/lap-solver.md.
struct PenaltyPiece {
  static constexpr PieceKind kKind = PieceKind::kQuadratic;
  static constexpr Family kFamily = kObjective;
  // A quadratic in the controls alone: the NLP takes its (constant) Hessian once and forms the
  // gradient from it (lap_nlp.cpp).
  static constexpr int K = 5;
  static bool active(const PieceContext& c) {
    return c.mgu_k_split_weight > 0.0 || c.control_regularization > 0.0;
  }
  static constexpr std::array<int, K> locals{kFa, kFw, kFkp, kFkm, kFb};
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext& c, const IntervalGeometry&,
                const M&) {
    return c.mgu_k_split_weight * (x[2] * (-x[3])) +
           c.control_regularization *
               (square(x[0]) + square(x[1]) + square(x[2]) + square(x[3]) + square(x[4]));
  }
};

// (34)-(36): fuel energy (f_a + f_w) ds, MJ.
struct FuelPiece {
  static constexpr PieceKind kKind = PieceKind::kLinear;
  static constexpr Family kFamily = Family::kFuel;
  static constexpr int K = 2;
  static constexpr std::array<int, K> locals{kFa, kFw};
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext& c, const IntervalGeometry& g,
                const M&) {
    return (x[0] + x[1]) * (c.sc.f_n * g.ds_m / c.sc.e_j);
  }
};

// Store -> MGU-K DC energy of the deploy part (31), P_k,dc dt, MJ.
struct DeployPiece {
  static constexpr PieceKind kKind = PieceKind::kThroughMean;
  static constexpr Family kFamily = Family::kDeploy;
  static constexpr bool kEnergyRow = true;  // convexified with fixed regimes (lap_nlp.hpp)
  static constexpr int K = 3;
  static constexpr std::array<int, K> locals{kY0, kY1, kFkp};
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext& c, const IntervalGeometry& g,
                const M&) {
    return of_mean(speeds(x[0], x[1], c).mean, controls_of<DeployPiece>(x), c, g);
  }
  template <typename T>
  static T of_mean(const T& mean, const std::array<T, K - 2>& u, const PieceContext& c,
                   const IntervalGeometry& g) {
    const T p = (c.sc.f_n * u[0]) * mean;
    return physics::with_quadratic_loss(c.car->alpha_k_per_w, p) / mean * (g.ds_m / c.sc.e_j);
  }
};

// MGU-K -> store DC energy of the harvest part (31), MJ (positive).
struct HarvestPiece {
  static constexpr PieceKind kKind = PieceKind::kThroughMean;
  static constexpr Family kFamily = Family::kHarvest;
  static constexpr bool kEnergyRow = true;  // convexified with fixed regimes (lap_nlp.hpp)
  static constexpr int K = 3;
  static constexpr std::array<int, K> locals{kY0, kY1, kFkm};
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext& c, const IntervalGeometry& g,
                const M&) {
    return of_mean(speeds(x[0], x[1], c).mean, controls_of<HarvestPiece>(x), c, g);
  }
  template <typename T>
  static T of_mean(const T& mean, const std::array<T, K - 2>& u, const PieceContext& c,
                   const IntervalGeometry& g) {
    const T p = (c.sc.f_n * u[0]) * mean;
    return physics::with_quadratic_loss(c.car->alpha_k_per_w, p) / mean * (-g.ds_m / c.sc.e_j);
  }
};

// (37): battery internal energy P_i dt, MJ (the store loses it): summed over the lap into (39)
// (family kBattery), or per interval into the node-state rows (kBatteryState).
template <Family F>
struct BatteryPiece {
  static constexpr PieceKind kKind = PieceKind::kThroughMean;
  static constexpr Family kFamily = F;
  static constexpr bool kEnergyRow = true;  // convexified with fixed regimes (lap_nlp.hpp)
  static constexpr int K = 6;
  static constexpr std::array<int, K> locals{kY0, kY1, kFa, kFw, kFkp, kFkm};
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext& c, const IntervalGeometry& g,
                const M&) {
    return of_mean(speeds(x[0], x[1], c).mean, controls_of<BatteryPiece>(x), c, g);
  }
  template <typename T>
  static T of_mean(const T& mean, const std::array<T, K - 2>& u, const PieceContext& c,
                   const IntervalGeometry& g) {
    const T f = c.sc.f_n * mean;  // force unit -> power
    return battery_internal_power_from_controls_w(*c.car, (u[0] + u[1]) * f, u[1] * f, u[2] * f,
                                                  u[3] * f) /
           mean * (g.ds_m / c.sc.e_j);
  }
  // of_mean's gradient and Hessian in (v_mean, u), written out: by Dual2 this piece cost ~40 %
  // of all derivative evaluations, and most of that work multiplies structural zeros. The same
  // equations as of_mean (tests/engine/lap/derivatives_test.cpp checks both against differences of
  // eval): with f = f_n v_mean the terminal power (30)-(32) is
  //   P_b = sum_j (alpha_j (f l_j)^2 + f l_j) + P_aux,  l = (f_k+, f_k-, h),
  // h = P_h / f linear in (f_a, f_w) by (29) (its coefficients taken from the model function),
  // then P_i = alpha_b P_b^2 + P_b (33) and the piece is P_i / v_mean * ds / e_j (37).
  static Dual2<5> of_mean_derivatives(double mean, const std::array<double, K - 2>& u,
                                      const PieceContext& c, const IntervalGeometry& g) {
    const Car& car = *c.car;
    const double fn = c.sc.f_n, f = fn * mean;
    // P_h = f (h_a f_a + h_w f_w): P_f = (f_a + f_w) f, w = f_w f.
    const double h_pf = physics::mgu_h_power_from_flows_w(car, 1.0, 0.0);
    const double h_w = physics::mgu_h_power_from_flows_w(car, 0.0, 1.0);
    struct Term {
      double alpha;
      std::array<double, 4> coef;  // l = coef . u
    };
    const Term terms[3] = {{car.alpha_k_per_w, {0.0, 0.0, 1.0, 0.0}},
                           {car.alpha_k_per_w, {0.0, 0.0, 0.0, 1.0}},
                           {car.alpha_h_per_w, {h_pf, h_pf + h_w, 0.0, 0.0}}};
    Dual2<5> pb(car.p_aux_w);  // inputs: 0 = v_mean, 1 + k = u[k]
    for (const Term& t : terms) {
      double l = 0.0;
      for (int k = 0; k < 4; ++k) l += t.coef[k] * u[k];
      const double a = t.alpha;
      pb.v += a * (f * l) * (f * l) + f * l;
      pb.g[0] += fn * (2.0 * a * f * l * l + l);
      pb.h[0] += fn * fn * 2.0 * a * l * l;
      const double du = 2.0 * a * f * f * l + f, dmu = fn * (4.0 * a * f * l + 1.0);
      for (int k = 0; k < 4; ++k) {
        if (t.coef[k] == 0.0) continue;
        pb.g[k + 1] += du * t.coef[k];
        pb.h[packed_index(k + 1, 0)] += dmu * t.coef[k];
        for (int q = 0; q <= k; ++q)
          pb.h[packed_index(k + 1, q + 1)] += 2.0 * a * f * f * t.coef[k] * t.coef[q];
      }
    }
    const double ab = car.alpha_b_per_w;
    const Dual2<5> pi = chain(pb, ab * pb.v * pb.v + pb.v, 2.0 * ab * pb.v + 1.0, 2.0 * ab);
    // E = s P_i / v_mean: d/dz (P_i / m) = P_i,z / m - P_i e_0 / m^2, and
    // d2 = P_i,zw / m - (P_i,z e_0w + P_i,w e_0z) / m^2 + 2 P_i e_0z e_0w / m^3.
    const double sc = g.ds_m / c.sc.e_j, im = 1.0 / mean;
    Dual2<5> e(pi.v * im * sc);
    for (int z = 0; z < 5; ++z) e.g[z] = sc * pi.g[z] * im;
    e.g[0] -= sc * pi.v * im * im;
    for (int z = 0; z < 5; ++z)
      for (int w = 0; w <= z; ++w) e.h[packed_index(z, w)] = sc * pi.h[packed_index(z, w)] * im;
    for (int z = 0; z < 5; ++z) e.h[packed_index(z, 0)] -= sc * pi.g[z] * im * im;
    e.h[0] += sc * (2.0 * pi.v * im * im * im - pi.g[0] * im * im);
    return e;
  }
};

// The node states' part of (37): E_b(s_{i+1}) - E_b(s_i), MJ, so that each row reads
// E_b(s_{i+1}) = E_b(s_i) - P_i dt. The last interval ends at E_b(S), which (39) fixes: its
// row has no kEb1 and is bounded by E_b,init + Delta E_b instead (lap_families.cpp).
struct BatteryStepPiece {
  static constexpr PieceKind kKind = PieceKind::kLinear;
  static constexpr Family kFamily = Family::kBatteryState;
  static constexpr int K = 2;
  static constexpr std::array<int, K> locals{kEb0, kEb1};
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext&, const IntervalGeometry&, const M&) {
    return x[1] - x[0];
  }
};

// The speed-dependent MGU-K deploy limit (2026 C5.2.8, regulations.mgu_k.deploy_taper) at the
// interval's mean speed, at the rules' measuring point: P_k+ (or its DC power (31)) <= p(v_mean),
// with p the table made smooth (physics::SmoothDeployTaper), per metre in units of sc.f_n.
struct DeployTaperPiece {
  static constexpr PieceKind kKind = PieceKind::kThroughMean;
  static constexpr Family kFamily = Family::kDeployTaper;
  static constexpr int K = 3;
  static constexpr std::array<int, K> locals{kY0, kY1, kFkp};
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext& c, const IntervalGeometry& g,
                const M&) {
    return of_mean(speeds(x[0], x[1], c).mean, controls_of<DeployTaperPiece>(x), c, g);
  }
  template <typename T>
  static T of_mean(const T& mean, const std::array<T, K - 2>& u, const PieceContext& c,
                   const IntervalGeometry&) {
    const T p = (c.sc.f_n * u[0]) * mean;
    const T measured =
        c.deploy_taper.at_dc ? physics::with_quadratic_loss(c.car->alpha_k_per_w, p) : p;
    return (measured - physics::smooth_deploy_taper_w(c.deploy_taper, mean)) / (c.sc.f_n * mean);
  }
};

// The full-throttle harvest limit (2026 C5.12.4, "superclip"): at full throttle the MGU-K may
// harvest at most H_ft, measured at the rules' point (DC: the power (31) into the store), while
// off the throttle the harvest limit H_0 applies. The NLP has no throttle, only the fuel power,
// and a step at P_f = P_f,max would be no constraint at all (the closure of {P_f < P_f,max} is
// everything), so the rule is the straight line between its two exact ends:
//   |P_k-,measured| <= H_0 - (H_0 - H_ft) P_f / P_f,max,
// exact at full fuel power and at none. It is the tightest bound through both ends whose
// feasible set in (P_f, |P_k-|) is convex (a concave right-hand side), so it adds no local
// minima; docs/model.md, "Full-throttle harvest". Per metre, in units of sc.f_n:
//   (|P_k-,measured| - H_0) / (f_n v_mean) + (H_0 - H_ft) (f_a + f_w) / P_f,max <= 0.
struct FullThrottleHarvestPiece {
  static constexpr PieceKind kKind = PieceKind::kThroughMean;
  static constexpr Family kFamily = Family::kFullThrottleHarvest;
  static constexpr int K = 5;
  static constexpr std::array<int, K> locals{kY0, kY1, kFa, kFw, kFkm};
  template <typename T, typename M>
  static T eval(const std::array<T, K>& x, const PieceContext& c, const IntervalGeometry& g,
                const M&) {
    return of_mean(speeds(x[0], x[1], c).mean, controls_of<FullThrottleHarvestPiece>(x), c, g);
  }
  template <typename T>
  static T of_mean(const T& mean, const std::array<T, K - 2>& u, const PieceContext& c,
                   const IntervalGeometry&) {
    const T p = (c.sc.f_n * u[2]) * mean;  // P_k- <= 0
    const T harvest =
        c.harvest_measured_at_dc ? -physics::with_quadratic_loss(c.car->alpha_k_per_w, p) : -p;
    const double drop = c.harvest_max_measured_w - c.full_throttle_harvest_w;
    return (harvest - c.harvest_max_measured_w) / (c.sc.f_n * mean) +
           (u[0] + u[1]) * (drop / c.fuel_power_max_w);
  }
};

// Every piece of the NLP, in the order their values are summed into a row.
template <typename... P>
struct PieceList {};
using LapPieceList =
    PieceList<TimePiece, PenaltyPiece, KineticForcePiece, ControlForcePiece, IntervalGripPiece,
              NodeGripPiece, FuelPowerPiece, MguKPowerPiece<1>, MguKPowerPiece<2>,
              MguKPowerPiece<3>, RearBrakePiece, BrakeBalancePiece, FuelPiece, DeployPiece,
              HarvestPiece, BatteryPiece<Family::kBattery>, BatteryPiece<Family::kBatteryState>,
              BatteryStepPiece, DeployTaperPiece, FullThrottleHarvestPiece>;

// Static checks of the list: every piece names a kind and a family (or the objective); a piece
// whose locals include kEb1 is linear (the last interval lacks it); every family has a piece.
template <typename P>
constexpr bool piece_is_well_formed() {
  constexpr PieceKind kind = P::kKind;
  constexpr Family family = P::kFamily;
  static_assert(index_of(family) <= kFamilyCount);
  bool uses_eb1 = false;
  for (int l : P::locals) uses_eb1 = uses_eb1 || l == kEb1;
  if (uses_eb1 && kind != PieceKind::kLinear) return false;
  if (kind == PieceKind::kThroughMean || kind == PieceKind::kOfSpeeds ||
      kind == PieceKind::kOfForce)
    if (P::locals[0] != kY0 || P::locals[1] != kY1) return false;
  if (kind == PieceKind::kOfForces)
    if (P::locals[0] != kYm || P::locals[1] != kY0 || P::locals[2] != kY1) return false;
  return true;
}
template <typename... P>
constexpr bool every_family_has_a_piece(PieceList<P...>) {
  for (int f = 0; f < kFamilyCount; ++f)
    if (!((index_of(P::kFamily) == f) || ...)) return false;
  return true;
}
template <typename... P>
constexpr bool all_well_formed(PieceList<P...>) {
  return (piece_is_well_formed<P>() && ...);
}
static_assert(all_well_formed(LapPieceList{}), "a piece's kind does not fit its locals");
static_assert(every_family_has_a_piece(LapPieceList{}), "a family has no piece in LapPieceList");

}  // namespace pitwall::engine::lap
