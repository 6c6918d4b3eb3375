#pragma once
// The lap plot (the paper's Fig. 5): speed, engine, MGU-K, MGU-H and friction-brake power,
// battery energy and (with two or more laps) the accumulated time difference to the first lap,
// against s. Corners and braking zones and the first lap's lift and coast are shaded
// (engine/analysis/lap_analysis.hpp).
#include <string>
#include <vector>

#include "api/svg_plot.hpp"
#include "engine/lap/lap_solution.hpp"
#include "engine/model/track.hpp"

namespace pitwall::api {

struct PlotLap {
  std::string label;
  const engine::LapSolution* solution = nullptr;
};
// `track` is the sampled track the laps were solved on (for the shading of corners).
svg::Chart lap_plot_chart(const std::string& title, const engine::Track& track,
                          const std::vector<PlotLap>& laps);

}  // namespace pitwall::api
