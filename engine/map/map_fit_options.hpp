#pragma once
// Options of the map fit (§V), kept with the fitted map so that a map records how it was made.
#include <cstdint>

#include "engine/map/lm_trainer.hpp"

namespace pitwall::engine {

// How nominal points are assigned to N1 (falling branch) and N2 (rising branch), eq. (58).
struct BranchOptions {
  int min_line_points = 3;  // a line of constant (ΔE_b, m) needs this many distinct ΔE_f
  int neighbours = 12;      // points off such lines: local slope from this many neighbours
  // How far up the rising branch N2 is fitted. A line's point right of its kink whose lap time
  // exceeds the kink's by more than this is *far*: N2 is only held at or above the kink's lap
  // time + far_rising_cap_s there (a lower-bound hinge), and N1 below that value, instead of
  // fitting the point. Far up the branch the lap solver's minima come in families seconds apart
  // (docs/lap-solver.md, "Rising branch: the regimes decide"): a line's 96-100 MJ points mix
  // them, +10..+52 s next to +3..+7 s, and a network of 15-20 neurons that chases such a cliff
  // bends the kink region with it (default grid: rmse_nominal 0.60 s fitting them all, 0.024 s
  // with a cap of 3 s; docs/maps.md). Races do not live there: a lap 3 s slower than it need be
  // is what a plan avoids, and the floor keeps such laps at least that expensive in the map.
  // 0 = no cap: every rising point is fitted (maps fitted before the cap existed).
  double far_rising_cap_s = 3.0;
};

// Convexity of N1 and N2 in ΔE_b. The lap time is convex in the battery charge target (the data's
// second differences are +0.03..0.06 s/MJ^2), and a race plan (Problem 1) follows the sign of that
// curvature: a fit that bends the wrong way between the 0.5-1 MJ-spaced data (by -0.2 s/MJ^2 on
// the dense-battery rebuild, docs/maps.md) makes alternating charge and discharge laps optimal.
// Each network is therefore trained with squared hinges d2N/dΔE_b^2 >= min_curvature at
// collocation points across its branch's box (lm_trainer.hpp, CurvatureSamples): max{N1, N2} of
// functions convex in ΔE_b is convex in ΔE_b.
//
// Off by default: on the dense-battery rebuild of the default Bahrain data (docs/maps.md) weight 1
// makes T_nom convex in ΔE_b (min +0.004 s/MJ^2) and the race plan smooth, but costs accuracy
// (rmse_nominal 0.0137 s against 0.0107 s unshaped and 0.0118 s for the shipped map), so the
// shipped map is not refitted with it yet.
struct ConvexityOptions {
  double weight = 0.0;  // per collocation point (a data point weighs 1); 0 = no penalty
  double min_curvature_s_per_j2 = 0.0;
  int battery_points = 49;  // collocation values of ΔE_b, evenly over the branch's range
  // Collocation values of ΔE_f and m: the branch's data values, or this many evenly spaced over
  // the branch's range when the data has more (scattered data).
  int max_values = 24;
};

// Sobolev (gradient-enhanced) training of N1 and N2: a solved lap's sensitivities dT/dΔE_f,
// dT/dΔE_b, dT/dm (MapPoint::gradient, the multipliers of (36), (39) and the mass constraint)
// are fitted as well as its lap time, on the training points each network fits (lm_trainer.hpp,
// GradientSamples; docs/maps.md, "Gradient-enhanced fit"). Points without a gradient, hinges and
// far or lower-bound points add none, so a map whose points carry no gradients is fitted as
// without this.
//
// Weight 0.3: on the synthetic surface (noise 0.01 s on lap times, exact gradients) it brings
// the truth RMSE of T_nom on the compact test grid from 0.0137 s to 0.0085 s (weight 1: 0.0110,
// 3: 0.0186, the grid's noisy kinks pull harder on a stiffer slope fit), and on 100-800
// scattered points 3-7x lower than lap times alone (weights 0.3-3 alike, 0.1 worse); docs/maps.md.
// Points stored before builds kept the sensitivities carry none, so the shipped maps refit as
// before.
struct GradientOptions {
  // Per derivative component in normalised units (output per half-range of the input), relative
  // to a data point's weight 1; 0 = lap times only (maps fitted before points carried gradients).
  double weight = 0.3;
  // Whether N2 fits the rising branch's sensitivities too. Off: on solved laps they disagree with
  // the branch's own lap times, since up the branch the solver's minima come in families
  // (docs/lap-solver.md): default car, 810 kg, ΔE_b 0, dT/dΔE_f is +2.97 s/MJ at 89 MJ between
  // secants of +1.24 and +0.83 s/MJ, and fitting them made the default grid's map 1.8x worse on
  // the validation grid (docs/maps.md, "Gradient-enhanced fit"). The falling branch's agree
  // with its secants to the multipliers' accuracy (tests/api/map_build_test.cpp).
  bool rising_branch = false;
};

struct NominalFitOptions {
  int hidden = 20;  // neurons per network, as in the paper
  // Weight of the one-sided hinge that keeps each network at or below the data of the other
  // branch, so that the max in (58) picks the right branch (1 = same weight as a data point).
  double hinge_weight = 1.0;
  int min_branch_points = 8;  // fewer rising-branch points: N2 = N1 (and a warning)
  // A branch with fewer training points than this many per weight gets fewer neurons (>= 2).
  double min_points_per_weight = 2.0;
  BranchOptions branches;
  ConvexityOptions convexity;
  GradientOptions gradient;
  LmOptions lm;
};

enum class BatteryZetaForm : std::uint8_t { kPaper, kNetwork, kAuto };
const char* battery_zeta_form_name(BatteryZetaForm form);  // "paper", "network", "auto"

struct BatteryFitOptions {
  // A battery-limit point is "affected" by a bound when the bound slows it by more than
  // affected_min_s against its line's plateau (map_fit.cpp, battery_effect), or, if some line
  // has no plateau, when its residual over T_nom exceeds
  // max(affected_min_s, affected_rmse_factor * training RMSE of T_nom).
  // 5 ms: against a plateau the effect is exact to the solver's tolerance (~1e-5 s). With 20 ms
  // the correction ignores bounds that cost 15-25 ms a lap, and the race plan keeps the battery
  // where they do: on the default Bahrain map its laps re-solve 1.0 s slower over 57 laps than
  // the map says, and 0.11 s slower than the heuristic's; with 5 ms (the shipped map) 0.74 s,
  // and 0.41 s faster than the heuristic (docs/maps.md).
  double affected_min_s = 0.005;
  double affected_rmse_factor = 3.0;
  // The training RMSE of T_nom in that rule is taken near the battery points (nominal points at
  // their ΔE_f, widened to the next nominal ΔE_f each side), not over the whole map, whose
  // rising branch fits 3-6 times worse (map_fit.cpp). false: over all nominal training points
  // (what a stored map without this field was fitted with).
  bool affected_rmse_local = true;
  // Weighted squared-hinge loss for (κ_x, ζ_x) (see battery_fit.hpp): affected points count
  // affected_weight when the correction overestimates them and affected_weight *
  // underestimate_factor when it underestimates them; unaffected points count unaffected_weight
  // when the correction is active (> 0) at them.
  double affected_weight = 1.0;
  double underestimate_factor = 10.0;
  double unaffected_weight = 1.0;
  int min_affected_points = 3;  // fewer points affected by a bound: that correction is disabled
  int max_slices = 64;          // more distinct ΔE_b values than this: equal-count bins
  int zeta_hidden = 5;          // neurons of ζ_x(ΔE_b), eq. (61)
  LmOptions zeta_lm{.max_epochs = 300, .patience = 20, .restarts = 4, .weight_decay = 1e-6};
  // The form of ζ_x (BatteryCorrection, lap_time_map.hpp): the paper's N_x(ΔE_b), a network
  // N_x(ΔE_f, ΔE_b, E_b,init), or whichever of the two predicts the battery-limit validation
  // points better (map_fit.cpp). The paper's form is kept on a tie.
  BatteryZetaForm zeta_form = BatteryZetaForm::kAuto;
  int network_hidden = 6;  // neurons of the network form
};

struct MapFitOptions {
  std::uint64_t seed = 2023;          // split and restarts derive from it
  double validation_fraction = 0.25;  // the paper's 75/25 split
  NominalFitOptions nominal;
  BatteryFitOptions battery;
};

}  // namespace pitwall::engine
