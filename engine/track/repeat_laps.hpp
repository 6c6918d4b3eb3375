#pragma once
// A run of laps as one track: the lap's samples `laps` times in a row, so that one NLP drives
// them all on one grid (LapProblem::laps, the full-race problem of engine/race_direct/). The
// run is closed like the lap: its last sample is followed by its first.
#include "engine/model/track.hpp"

namespace pitwall::engine::track {

// `lap` sampled (Track::s_m at i * step_m); laps >= 1. The pit lane is the first lap's; each
// lap has its own copies of the Straight Mode zones (a zone across the lap's start line runs
// from the end of one lap into the next, and from the last lap's end into the first's start).
Track repeat_laps(const Track& lap, int laps);

}  // namespace pitwall::engine::track
