#pragma once
// The adaptive map build: instead of a grid, the points engine::run_adaptive_sampling chooses
// (a space-filling design, then rounds where a committee of fits disagrees), solved in worker
// processes and stored in a build database as they finish (api/map_chains.hpp), then fitted
// as `map fit` fits a grid build (api::fit_map_points) and kept as a map artifact.
//
// Identity: the build's inputs as resolve_map_inputs hashes them without the grid (track, car,
// rules, variant, step, solver options) plus the adaptive design (its box, sizes, committee,
// seed); not the target RMSE or the solve budget. The loop's choices follow from the solved
// points alone, so a build killed at any moment resumes by replaying them (stored points are
// read back by index, never solved again), and a larger budget continues the same sequence.
#include <chrono>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/map_build.hpp"
#include "api/report.hpp"
#include "engine/map/adaptive_sampling.hpp"

namespace pitwall::api {

// The grid of off-grid points an adaptive map and the grid map of the same inputs are both
// measured on (data/grids/validation.json), unless a request names another or none.
inline constexpr const char* kDefaultValidationGrid = "validation";

// The lap solver's iteration budget for an adaptive build's points (part of its identity).
inline constexpr int kAdaptiveMaxIterations = 150;

struct AdaptiveBuildRequest {
  // The inputs; their grid (by default the variant's, default_grid_of) gives the design's box:
  // each axis from its least to its largest value, the battery-limit set at its ΔE_f and m.
  MapInputs inputs;
  // Sizes, committee and seed (the box is the grid's whatever this holds).
  engine::AdaptiveDesign design;
  double target_rmse_s = 0.03;
  int max_solves = 420;
  std::size_t jobs = 0;  // worker processes; 0: available_cpus()
  std::string db_path;   // empty: <cache>/builds/<adaptive id>.db
  std::vector<std::string> worker_command;
  std::chrono::milliseconds chain_timeout{std::chrono::minutes(20)};
  // A grid whose points both maps are measured on (built, and cached, as any grid build);
  // empty: no validation.
  std::string validation_grid = kDefaultValidationGrid;
  std::string out_dir;  // where the map is written; empty: <cache>/maps
  std::string name;     // its file stem; empty: the first 16 characters of its id
};

struct AdaptiveBuildProgress {
  int round = 0;
  std::size_t solves = 0;   // points chosen so far (solves - unsolved ran the lap solver)
  std::size_t resumed = 0;  // of them, read back from the database in this run
  std::size_t solved = 0;   // of them, solved in this run
  std::size_t failed = 0;   // not answered (failed solves)
  // Stored without a solve: skipped or bounded up the rising branch (api/rising_branch_stop.hpp);
  // they do not count against the solve budget.
  std::size_t unsolved = 0;
  double points_per_s = 0.0;
  double estimate_s = -1.0;  // the last round's estimated rmse; < 0 before the first fit
  bool round_done = false;   // a round's fit finished (a milestone)
};

// The design for `inputs`: `sizes`' counts, committee and seed in the box of the inputs' grid.
engine::AdaptiveDesign adaptive_design_for(const ResolvedMapInputs& inputs,
                                           const engine::AdaptiveDesign& sizes);
// The adaptive build's identity (its hashed inputs) and id.
ResolvedMapInputs resolve_adaptive_inputs(const MapInputs& inputs,
                                          const engine::AdaptiveDesign& design);

// Runs (or resumes) the build, fits and writes the map, and measures it and the grid map of the
// same inputs on the validation grid. `progress` after every stored point and round;
// `validation_progress` during the validation grid's build; `cancelled` is polled (a cancelled
// build stores what it solved and writes no map).
Report build_adaptive_map(
    const AdaptiveBuildRequest& request,
    const std::function<void(const AdaptiveBuildProgress&)>& progress,
    const std::function<void(const MapBuildProgress&)>& validation_progress = {},
    const std::function<bool()>& cancelled = [] { return false; });

}  // namespace pitwall::api
