#pragma once
// The map-build use case (paper §V, "Data generation"): run the lap solver over a grid in
// worker processes and store every point durably as it finishes. Resumable (a restarted build
// solves only what is not stored), shardable (--shard k/n runs every n-th chain, or an Indexed
// Job's pods each their own: shard_of_job_index), and the same code path for the CLI and the
// server's map jobs. Every build database records the build's inputs, so that its shards merge
// and fit without being told them again (merge_map_shards).
#include <chrono>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/map_grid.hpp"
#include "api/report.hpp"
#include "engine/lap/lap_problem.hpp"
#include "engine/map/map_fit_options.hpp"
#include "engine/model/limits.hpp"

namespace pitwall::api {

struct Shard {
  std::size_t k = 1;  // 1-based
  std::size_t n = 1;
};
// Parses "k/n" (1 <= k <= n <= 10000); InputError naming `field` otherwise.
Shard parse_shard(const std::string& text, const std::string& field);

// How the caller names each input in its errors: the request body's keys by default, a CLI's
// flags ("--track"), or a race's (its --track and --car name the maps it looks up).
struct MapInputFields {
  std::string track = "track";
  std::string car = "car";
  std::string regulations = "regulations";
  std::string grid = "grid";
  std::string variant = "variant";
  std::string step_m = "step_m";
};

// The number of shards of a build (`--shard-count`).
inline constexpr engine::FieldLimit kShardCountLimit{
    "shard-count", "1", 1.0, 10000.0, true, true, false, "shards of one build, as in --shard k/n"};
// The shard of one pod of a Kubernetes Indexed Job with `count` completions: the Job numbers its
// pods from 0 (JOB_COMPLETION_INDEX), shards count from 1, so index i is shard i+1 of `count`.
// `index` is the variable's value (nullptr: unset); InputError naming JOB_COMPLETION_INDEX when
// it is unset or not a whole number in 0..count-1.
Shard shard_of_job_index(std::size_t count, const char* index);

struct MapInputs {
  std::string track = "bahrain";
  std::string car = "f1-2021";
  std::string regulations = "f1-2014-2021";
  std::string grid;                 // empty: the variant's default grid (default_grid_of)
  std::string variant = "nominal";  // nominal | in-lap | out-lap | overtake
  double step_m = 5.0;
  MapInputFields fields = {};  // not an input: only how errors name them
};

// The grid a map of `variant` is built on unless one is named: the regulations' `map_grids`
// (map_grids_of), by default "default" for normal laps and "pit" (data/grids/pit.json) for
// in-laps and out-laps, which are one or two laps of a race and so need the range, not the
// density, of the normal laps' grid; Overtake laps take the normal laps' grid (they differ from
// normal laps by less than a sparse grid's fit error). Each era has its own, since race fuel,
// car mass and the battery rules set the ranges a race uses (f1-2026: "f1-2026" and
// "f1-2026-pit"). A built-in track whose laps burn other fuel than the grid is made for (the
// race fuel over another number of laps) has its own version of it, dense where its races lie,
// as data/grids/<track>-<grid>.json (spa-default, spa-pit), taken when it exists.
std::string default_grid_of(const std::string& variant, const std::string& regulations,
                            const std::string& regulations_field = "regulations",
                            const std::string& track = "");
// inputs.grid, or the variant's default grid when it is empty.
std::string grid_of(const MapInputs& inputs);

// Everything a map depends on, resolved: the lap setup, the grid, the solver options and the
// content hash that is the map's id.
struct ResolvedMapInputs {
  engine::LapProblem setup;  // fuel, battery and mass are set per point
  MapGrid grid;
  engine::LapOptions options;
  nlohmann::json inputs;  // hashed: track samples, car, rules, grid, variant, solver settings
  std::string id;         // content_hash(inputs)
  // engine::lap_solver_revision() of this binary: recorded, not hashed (docs/maps.md, "Shipped
  // maps and staleness"). For inputs read back from a build database, the revision it records.
  std::string solver_revision;
  // The names the inputs were resolved from, which a fitted map's provenance shows.
  MapInputs request;
};
ResolvedMapInputs resolve_map_inputs(const MapInputs& inputs);

// What a build database records as its build's inputs when it is created: the hashed inputs and,
// beside them, the solver revision of the binary that started the build and the request that
// named the inputs ("request": track, car, regulations, grid, variant, step_m).
nlohmann::json build_record(const ResolvedMapInputs& inputs);
// The inputs of the build database at `db_path`, recovered from its record alone: the track,
// car, rules, grid and solver options as they were hashed (no file or built-in is read again,
// so a shard built from a local file merges where that file is not), the request's names and
// the recorded solver revision. InputError naming `field` when the file is not a build
// database, when its record does not hash to the build's id, or when it was written before
// build databases recorded their request (merge such shards with the build's input flags).
ResolvedMapInputs recorded_map_inputs(const std::string& db_path, const std::string& field);
// The solver revision a build database's record names; kUnrecordedSolverRevision for one
// written before revisions were recorded (or an empty record).
inline constexpr const char* kUnrecordedSolverRevision = "unrecorded";
std::string recorded_solver_revision(const std::string& build_record_json);

// The options `pitwall map fit` fits a build's points with. The build reads its far-rising stop
// from them (api/rising_branch_stop.hpp): it skips what this fit would only floor.
engine::MapFitOptions build_fit_options();

// Whether a stored point's status answers it: a converged solve, or a lower bound beyond the
// far-rising cap (api/rising_branch_stop.hpp). Everything else is a failure or was not solved;
// the build counts those as failed, and the fit leaves them out.
bool is_answered(const std::string& status);

struct MapBuildRequest {
  MapInputs inputs;
  std::size_t jobs = 0;  // worker processes; 0: available_cpus()
  Shard shard;
  std::string db_path;                      // empty: <cache>/builds/<id>[.shard-k-of-n].db
  std::vector<std::string> worker_command;  // e.g. {"/usr/bin/pitwall", "worker"}
  std::chrono::milliseconds chain_timeout{std::chrono::minutes(20)};
};

struct MapBuildProgress {
  std::size_t total = 0;      // points in this shard
  std::size_t stored = 0;     // stored before this run (resumed)
  std::size_t done = 0;       // finished in this run
  std::size_t failed = 0;     // of all stored + done: not optimal/acceptable
  double points_per_s = 0.0;  // this run
  double eta_s = 0.0;
};

// Runs the build. `progress` is called after every point; `cancelled` is polled. Returns a
// report with the database path, counts and timing.
Report build_map_points(
    const MapBuildRequest& request, const std::function<void(const MapBuildProgress&)>& progress,
    const std::function<bool()>& cancelled = [] { return false; });

// Copies the points of a shard database into the build database `into` (created if needed);
// both must belong to the build `inputs` identifies. Returns the number of points added.
std::size_t merge_build_shard(const ResolvedMapInputs& inputs, const std::string& into,
                              const std::string& shard_path);

struct MapMergeRequest {
  // Shard databases, or folders standing for the shard databases in them (the files named
  // <id>.shard-K-of-N.db, as `map build --shard` names them).
  std::vector<std::string> shards;
  // The build, when named by its inputs: every shard must be of it. None: the inputs are the
  // first shard's record (recorded_map_inputs) and every other shard must be of the same build.
  std::optional<MapInputs> inputs;
  std::string db_path;  // empty: the build's default database (default_build_db)
  // Refuse a merged build with points missing, naming the shards that lack them (InputError
  // naming "shards"), as a fit would.
  bool require_complete = false;
};
struct MapMerge {
  ResolvedMapInputs inputs;
  std::string db_path;
  bool complete = false;  // every grid point is stored
  Report report;          // the shards, points added, stored and missing
};
// Merges the shards into one build database, refusing shards of different builds (InputError
// naming "shards" and both ids).
MapMerge merge_map_shards(const MapMergeRequest& request);

// The default database file of a build (and shard).
std::string default_build_db(const std::string& id, const Shard& shard);

}  // namespace pitwall::api
