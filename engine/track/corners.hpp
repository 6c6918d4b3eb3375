#pragma once
// Corners of a sampled track, for reports: maximal runs of samples turning one way with
// |curvature| >= min_curvature_per_m (default R <= 400 m, below which an F1 car at full
// downforce must lift somewhere). Each run is one corner; its apex is the sample of largest
// |curvature|. A chicane is two corners (the sign changes).
#include <vector>

#include "engine/model/track.hpp"

namespace pitwall::engine::track {

struct Corner {
  double s_start_m = 0.0;
  double s_apex_m = 0.0;
  double s_end_m = 0.0;  // end of the last sample's cell; may exceed the loop length (wraps)
  double min_radius_m = 0.0;
  int direction = 0;  // +1 left, -1 right
};

inline constexpr double kCornerMinCurvaturePerM = 1.0 / 400.0;

std::vector<Corner> find_corners(const Track& track,
                                 double min_curvature_per_m = kCornerMinCurvaturePerM);

}  // namespace pitwall::engine::track
