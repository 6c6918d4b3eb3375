#pragma once
// How a racing line is sampled for the solvers: the constant step of engine::Track. Every
// request that names a track by its line (laps, maps, races, car fits) states it.
#include <vector>

#include "engine/model/limits.hpp"

namespace pitwall::engine {

struct TrackSampling {
  double step_m = 5.0;

  std::vector<FieldProblem> problems(const FieldNamer& namer = {}) const;
};

inline const std::vector<LimitRow<TrackSampling>>& track_sampling_limit_table() {
  static const std::vector<LimitRow<TrackSampling>> table = {
      {{"step_m", "m", 0.5, 50.0, true, true, false,
        "finer than the racing lines' own spacing adds nodes, not detail; coarser than a chicane "
        "misses its corners"},
       [](const TrackSampling& t) { return t.step_m; }},
  };
  return table;
}

inline std::vector<FieldProblem> TrackSampling::problems(const FieldNamer& namer) const {
  std::vector<FieldProblem> out;
  apply_limits(track_sampling_limit_table(), *this, namer, "", out);
  return out;
}

}  // namespace pitwall::engine
