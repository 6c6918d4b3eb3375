#pragma once
// Cross-sections of a fitted lap-time map as SVG charts (api/svg_plot.hpp), like the paper's
// Figs. 7-10, each with the solved laps that lie on it as markers:
//   Fig. 7  T_nom vs ΔE_f for several ΔE_b at a fixed mass;
//   Fig. 8  T_nom vs ΔE_f at fixed ΔE_b and m with N1, N2 and max{N1, N2} (58) drawn
//           separately, the rising branch (N2 > N1) shaded, so the kink is visible;
//   Fig. 9  T_nom vs m for a few ΔE_f at fixed ΔE_b;
//   Fig. 10 ΔT_b = max{0, ΔT_lower, ΔT_upper} (62) vs E_b,init for every ΔE_b of the
//           battery-limit data, with those points' residuals T - T_nom as markers.
// The fitted lines are evaluate_map at the plotted inputs; nothing is smoothed or resampled.
#include <optional>
#include <string>
#include <vector>

#include "api/map_use_cases.hpp"
#include "api/report.hpp"
#include "api/svg_plot.hpp"
#include "engine/map/lap_time_map.hpp"
#include "engine/map/map_point.hpp"
#include "engine/model/limits.hpp"

namespace pitwall::api {

// Points per fitted line of a cross-section plot.
inline constexpr engine::FieldLimit kMapPlotSamplesLimit{
    "samples", "1",  20.0,  2000.0,
    true,      true, false, "enough to draw the fit's kink; more only grows the SVG"};

struct MapPlotOptions {
  // Mass of Figs. 7, 8; default: the data's mass nearest the middle of the map's mass range
  // (the middle itself when there are no points). Must lie in the map's range.
  std::optional<double> mass_kg;
  // ΔE_b of Figs. 8, 9 (and one of the lines of Fig. 7); default 0. Must lie in the range.
  std::optional<double> battery_delta_j;
  int samples = 161;  // per fitted line, within kMapPlotSamplesLimit
};

// The inputs the cross-sections are taken at, after defaults.
struct MapPlotInputs {
  double mass_kg = 0.0;
  double battery_delta_j = 0.0;
  std::vector<std::string> notes;  // e.g. no data on the chosen line
};
// InputError naming "mass_kg" / "battery_delta_mj" / "samples" for values outside the map's
// range (the map does not extrapolate; nothing is clamped).
MapPlotInputs resolve_plot_inputs(const engine::LapTimeMap& map,
                                  const std::vector<engine::MapPoint>& points,
                                  const MapPlotOptions& options);

// Which map inputs and which piece of the map a fitted line of a chart plots (y[i] is that
// piece of evaluate_map(inputs[i])), so a test can check every plotted value.
enum class MapPiece { kNominal, kN1, kN2, kBatteryCorrection };
struct PlottedLine {
  std::size_t panel = 0;
  std::size_t series = 0;
  MapPiece piece = MapPiece::kNominal;
  std::vector<engine::MapInput> inputs;
};

struct MapFigure {
  std::string name;    // file suffix, e.g. "fig7-fuel"
  std::string figure;  // the paper's figure number, e.g. "7"
  svg::Chart chart;
  std::vector<PlottedLine> lines;  // every fitted line; the other series are data markers
};

// The four charts. `points` are the map's stored points (read_map_points); empty: fitted lines
// only. `title` prefixes every chart title.
std::vector<MapFigure> map_figures(const engine::LapTimeMap& map,
                                   const std::vector<engine::MapPoint>& points,
                                   const MapPlotInputs& inputs, const std::string& title,
                                   int samples = 161);

struct MapPlotRequest {
  MapPlotOptions options;
  std::string out_dir;  // empty: the current directory; created if needed
};
// Writes <out_dir>/<map file stem>-<figure name>.svg for the four figures; the report lists
// the files with their number of series. The points come from the .points.csv beside the map
// (fitted lines only, with a note, when there is none).
Report plot_map(const StoredMap& map, const MapPlotRequest& request);

}  // namespace pitwall::api
