#pragma once
// The fitted lap-time map M of §V (eq. 56), split additively as in eq. (57):
//   T_lap = T_nom(ΔE_f, ΔE_b, m) + ΔT_b(E_b,init, ΔE_b)
//   T_nom = max{N1, N2}                                        (58)
//   ΔT_b  = max{0, ΔT_lower, ΔT_upper}                         (62)
//   ΔT_x  = κ_x E_b,init + ζ_x(ΔE_b),   ζ_x = N_x(ΔE_b)        (59)-(61)
// (or ζ_x = N_x(ΔE_f, ΔE_b, E_b,init) where the data need it: BatteryCorrection).
// Each piece is smooth; the race NLP uses them separately in the epigraph form (63)-(65), so
// evaluation returns every piece with its gradient and Hessian in all four inputs.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/map/map_fit_options.hpp"
#include "engine/map/map_point.hpp"
#include "engine/map/tanh_network.hpp"

namespace pitwall::engine {

struct InputRange {
  double min = 0.0;
  double max = 0.0;
  bool contains(double v) const;  // with a relative tolerance of 1e-9 of the width
};

// The box of inputs the map was fitted on (ANNs interpolate, they do not extrapolate): ΔE_f,
// ΔE_b and m from the nominal data, E_b,init from the battery-limit data. It is a box, not the
// feasible set (E_b,init + ΔE_b must also stay within the battery window).
struct MapRanges {
  InputRange fuel_j;
  InputRange battery_delta_j;
  InputRange mass_kg;
  InputRange battery_init_j;

  const InputRange& operator[](int i) const;
};

// A battery-limit correction ΔT_x = κ_x E_b,init + ζ_x (eqs. 59-61). A disabled one (no
// affected points of its kind in the data) is the constant kDisabledCorrection_s, which never
// wins the max in (62) and keeps the epigraph constraint (64) harmless.
//
// ζ_x has one of two forms, told apart by the network's inputs:
//  - the paper's ζ_x = N_x(ΔE_b) (kZetaPaperInputs): the bound's cost is linear in E_b,init and
//    does not depend on the fuel allocation. It fits the 2014-21 maps.
//  - ζ_x = N_x(ΔE_f, ΔE_b, E_b,init) (kZetaNetworkInputs): under the 2026 rules a store that is
//    full at the start stops the lap harvesting before it deploys, and the cost grows
//    nonlinearly in E_b,init and with the fuel the lap burns (the more fuel, the more energy
//    the lap cycles through the store). docs/maps.md, "Battery correction".
inline constexpr double kDisabledCorrection_s = -1.0;
inline constexpr int kZetaPaperInputs = 1;
inline constexpr int kZetaNetworkInputs = 3;

struct BatteryCorrection {
  bool enabled = false;
  double kappa_s_per_j = 0.0;  // κ_x: < 0 for the lower bound, > 0 for the upper bound
  TanhNetwork zeta;            // ζ_x in s: inputs ΔE_b, or ΔE_f, ΔE_b, E_b,init (J)

  PieceEval eval(const MapInput& in) const;
  double value(const MapInput& in) const;
};

// Quality on the validation split (25 % of the points, never used to fit).
struct MapMetrics {
  double rmse_nominal_s = 0.0;  // T_nom vs nominal validation points
  double max_abs_nominal_s = 0.0;
  double rmse_battery_s = 0.0;  // full map vs battery-limit validation points
  double max_abs_battery_s = 0.0;
  double rmse_full_s = 0.0;  // both sets: nominal points by T_nom, battery points by T_lap
  double max_abs_full_s = 0.0;
  double train_rmse_nominal_s = 0.0;
  double mean_lap_time_s = 0.0;  // over the validation points, for relative errors
  // Share of the affected battery validation points whose lap-time increase the map does not
  // underestimate by more than affected_threshold_s (the correction is meant to be conservative).
  double battery_conservative_fraction = 1.0;
  double affected_threshold_s = 0.0;  // residual above which a battery point counts as affected
  // Far rising points (BranchOptions::far_rising_cap_s) are not in the RMSEs above: the fit only
  // holds T_nom at or above their floor. The least T_nom - floor over them (train and
  // validation; 0 when there are none): >= 0 when the map keeps every one at least as slow.
  double far_rising_min_margin_s = 0.0;
};

struct MapPointCounts {
  std::size_t nominal_total = 0;  // ok nominal points
  std::size_t nominal_train = 0;
  std::size_t nominal_validation = 0;
  std::size_t nominal_falling = 0;     // assigned to N1 (points at the kink count for both)
  std::size_t nominal_rising = 0;      // assigned to N2
  std::size_t nominal_lines = 0;       // lines of constant (ΔE_b, m) used for the assignment
  std::size_t nominal_far_rising = 0;  // rising points held above a floor, not fitted
  std::size_t battery_total = 0;       // ok battery-limit points
  std::size_t battery_train = 0;
  std::size_t battery_validation = 0;
  std::size_t battery_affected_lower = 0;  // training points affected by each bound
  std::size_t battery_affected_upper = 0;
  std::size_t excluded = 0;  // points with ok == false
};

struct LapTimeMap {
  TanhNetwork n1;  // falling branch (more fuel, faster)
  TanhNetwork n2;  // rising branch past the kink
  BatteryCorrection lower;
  BatteryCorrection upper;
  MapRanges ranges;
  MapMetrics metrics;
  MapPointCounts counts;
  MapFitOptions fit_options;  // the options this map was fitted with
};

struct MapEval {
  double lap_time_s = 0.0;
  PieceEval total;    // derivatives of the active pieces of both max (a generalised gradient)
  PieceEval nominal;  // max{N1, N2}
  PieceEval n1;
  PieceEval n2;
  PieceEval lower;
  PieceEval upper;
  double battery_correction_s = 0.0;  // max{0, ΔT_lower, ΔT_upper}
  bool in_range = true;
  std::vector<std::string> out_of_range;  // names of inputs outside MapRanges
};

// Evaluates every piece; never refuses an input outside the ranges, but flags it.
MapEval evaluate_map(const LapTimeMap& map, const MapInput& in);

// Values only (cheap): T_nom and T_lap.
double nominal_lap_time_s(const LapTimeMap& map, double fuel_j, double battery_delta_j,
                          double mass_kg);
double map_lap_time_s(const LapTimeMap& map, const MapInput& in);

// Names of the inputs outside the map's ranges.
std::vector<std::string> out_of_range_inputs(const MapRanges& ranges, const MapInput& in);

// A nominal-branch network (three inputs) as a piece of the four-input map.
PieceEval nominal_piece(const TanhNetwork& net, const MapInput& in);

}  // namespace pitwall::engine
