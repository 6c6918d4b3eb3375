#pragma once
// Map use cases after the build: fit a build's points into the paper's map and keep it
// as an artifact, find a map by its id (the hash of its inputs), show and evaluate it. Both
// front ends call these.
//
// Artifacts: <name>.json (api/map_json.hpp, provenance filled here) and <name>.points.csv (the
// solved points it was fitted on, so its metrics can be recomputed). They are looked up first in
// data/maps/ (shipped) and then in <cache>/maps/.
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "api/map_build.hpp"
#include "api/map_json.hpp"
#include "api/report.hpp"
#include "engine/map/map_point.hpp"
#include "storage/map_build_store.hpp"

namespace pitwall::api {

struct StoredMap {
  MapDocument document;
  std::filesystem::path path;
  std::string id;
};

// The map with this id, if one is stored (shipped or cached).
std::optional<StoredMap> find_map(const std::string& id);
// The maps shipped in data/maps, by file name.
std::vector<StoredMap> shipped_maps();
// A map named by a file path, an id (or a unique id prefix of at least 8 characters), or the
// inputs that identify it. InputError naming `field` when there is none, saying how to build it.
StoredMap resolve_map(const std::string& file_or_id, const std::string& field);
StoredMap map_for_inputs(const MapInputs& inputs);

// The solved points of a stored map, in the order it was fitted on.
std::vector<engine::MapPoint> read_map_points(const StoredMap& map);

// §V's ripple check decides between nominal fits (engine/map/map_fit.hpp): up to this many
// initialisations, the first without a false minimum kept, so that a fit stays well under the
// 20 s goal.
inline constexpr int kNominalFitAttempts = 4;

struct MapFitRequest {
  MapInputs inputs;
  std::string db_path;  // empty: the build's default database
  std::string out_dir;  // empty: <cache>/maps
  std::string name;     // file stem; empty: the first 16 characters of the id
};
// Fits the build's points and writes the artifact. InputError when the build has too few
// successful points, naming how many and how many are needed.
Report fit_map(const MapFitRequest& request);
// The same for inputs already resolved (request.inputs is not read): a merged build's, which
// recorded_map_inputs recovers from its shards.
Report fit_map(const ResolvedMapInputs& inputs, const MapFitRequest& request);

// What a fit is made of: the points (inadmissible ones left out, counted), the solver revision
// that solved them and provenance members to add to (or replace in) the map's.
struct MapFitData {
  std::vector<engine::MapPoint> points;
  std::size_t inadmissible = 0;
  std::string solver_revision = kUnrecordedSolverRevision;
  nlohmann::json provenance = nlohmann::json::object();
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
};
// The fit of fit_map (ripple-checked where the grid names a nominal fuel energy) and the artifact
// it writes, on points a caller gathered: a grid build's stored points, an adaptive build's.
Report fit_map_points(const ResolvedMapInputs& inputs, const MapFitData& data,
                      const MapFitRequest& request);

// A stored point as the fit reads it: ok when answered (api::is_answered) with a lap time, a
// lower bound when it is a tangent bound of the far rising branch.
engine::MapPoint to_map_point(const storage::MapPointRecord& record);
// A build's stored points as the fit reads them (to_map_point), inadmissible ones left out and,
// with `inadmissible`, counted there.
std::vector<engine::MapPoint> fit_points_of(const std::vector<storage::MapPointRecord>& records,
                                            std::size_t* inadmissible = nullptr);

Report show_map(const StoredMap& map);

struct MapEvalRequest {
  std::vector<engine::MapInput> points;
  bool derivatives = false;  // gradient and Hessian of every piece
};
Report evaluate_map_points(const StoredMap& map, const MapEvalRequest& request);

}  // namespace pitwall::api
