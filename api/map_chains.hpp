#pragma once
// Solving chains of map points in worker processes and storing each answer as it arrives: the
// one place a map build's "point" messages are read (api/worker_protocol.hpp) and written to
// its build database, shared by the grid build (api/map_build.hpp) and the adaptive build
// (api/map_adaptive_build.hpp).
#include <chrono>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/map_grid.hpp"
#include "api/worker_protocol.hpp"
#include "engine/lap/lap_problem.hpp"
#include "storage/map_build_store.hpp"

namespace pitwall::api {

struct PointChainRun {
  nlohmann::json setup;  // the lap setup (api/lap_json.hpp); fuel, battery and mass per point
  engine::LapOptions options;
  ChainPolicy policy;
  std::size_t jobs = 1;  // worker processes (at most one per chain)
  std::vector<std::string> worker_command;
  std::chrono::milliseconds chain_timeout{std::chrono::minutes(20)};
};

// Solves each chain in order on one worker (each solve warm-started from the last converged
// one) and stores every answer in `store` the moment it arrives, then calls `on_stored` with
// it. A chain whose worker died or failed is resumed after the point it was on, which is stored
// as "worker_failure" with the reason, so one point that crashes the solver cannot stall a
// build. Returns when every point is stored or `cancelled` says so.
void solve_point_chains(std::vector<std::vector<GridPoint>> chains, const PointChainRun& run,
                        storage::MapBuildStore& store,
                        const std::function<void(const storage::MapPointRecord&)>& on_stored,
                        const std::function<bool()>& cancelled);

// A grid point's row before it is solved: its index, data set and inputs.
storage::MapPointRecord record_of(const GridPoint& p);

}  // namespace pitwall::api
