#pragma once
// The ripple check of §V: a single network fitted to T_nom showed tiny ripples in the flat part of
// the map (95-105 % of the nominal ΔE_f, Fig. 8) and the race optimisation exploited their false
// local minima. This check samples the fitted T_nom densely along every line of constant
// (ΔE_b, m) of the data through that region and reports each local minimum of the fit that the
// data does not have: no local minimum of the data on that line within explain_spacings data
// spacings. The fit's lowest minimum on a line is the data's kink when the line's lowest data
// point lies in the window (noise moves the data's minimum along a flat bottom).
#include <cstddef>
#include <functional>
#include <vector>

#include "engine/map/lap_time_map.hpp"
#include "engine/map/map_point.hpp"

namespace pitwall::engine {

struct RippleCheckOptions {
  double nominal_fuel_j = 0.0;  // 100 % of ΔE_f (e.g. race fuel energy / laps); > 0
  double lo_fraction = 0.95;
  double hi_fraction = 1.05;
  int samples = 401;  // per line, equally spaced over the window
  // Shallower minima are below the map's accuracy (a validation RMSE of about 0.03 s), not
  // ripples worth another initialisation: forcing a fit free of them can cost accuracy where races
  // live. Fitting the default car's Bahrain map again until its two 2.9 ms minima are gone
  // (32 initialisations) puts the kink of Fig. 8 0.1-0.2 s wrong at high masses, and its race
  // plan re-solved lap by lap loses 1.9 s to the heuristic; the first fit's plan gains 0.8 s.
  double depth_tolerance_s = 5e-3;
  std::size_t min_line_points = 3;  // data points a line needs to be checked
  // A fit minimum within this many data spacings of a local minimum of the data is the data's
  // (noise on a flat bottom moves the data's minimum by a spacing or two).
  double explain_spacings = 2.0;
};

struct RippleMinimum {
  double fuel_j = 0.0;
  double battery_delta_j = 0.0;
  double mass_kg = 0.0;
  double depth_s = 0.0;    // how far the fit rises on both sides within the window
  double value_s = 0.0;    // T_nom at the minimum
  bool explained = false;  // the data has a local minimum within one spacing
};

struct RippleReport {
  std::size_t lines_checked = 0;
  std::vector<RippleMinimum> minima;  // every local minimum of the fit found in the windows
  std::size_t unexplained = 0;        // those the data does not have
  double max_unexplained_depth_s = 0.0;
  bool ok() const { return unexplained == 0; }
};

using NominalFunction =
    std::function<double(double fuel_j, double battery_delta_j, double mass_kg)>;

// `points`: the nominal data (not-ok and battery-limit points are ignored).
RippleReport check_ripples(const NominalFunction& t_nom, const std::vector<MapPoint>& points,
                           const RippleCheckOptions& options);
RippleReport check_ripples(const LapTimeMap& map, const std::vector<MapPoint>& points,
                           const RippleCheckOptions& options);

}  // namespace pitwall::engine
