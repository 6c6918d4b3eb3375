#pragma once
// The database of one map build: the build's inputs and one row per grid point,
// written as each point finishes so that a build killed at any moment (SIGKILL included)
// resumes without recomputing or losing a stored point. Shards of one build are separate files
// with the same inputs and are merged into one.
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "storage/database.hpp"

namespace pitwall::storage {

struct MapPointRecord {
  std::int64_t index = 0;        // position in the build's grid (stable across runs and shards)
  std::string dataset;           // "nominal" (no battery path bounds) or "battery"
  double fuel_j = 0.0;           // ΔE_f
  double battery_delta_j = 0.0;  // ΔE_b
  double mass_kg = 0.0;
  double battery_init_j = 0.0;
  std::string status;                // the lap solver's status name, e.g. "optimal", "infeasible"
  std::string reason;                // empty when optimal
  std::optional<double> lap_time_s;  // set when the solve succeeded
  std::int64_t iterations = 0;
  double solve_time_s = 0.0;
  // The lap solver's sensitivities at the point (engine::LapSensitivities): set for a converged
  // solve, absent for a failed one, a lower bound, a point stored before builds kept them, and
  // dT/dΔE_f for a lap without the fuel constraint (36).
  std::optional<double> dt_dfuel_s_per_j;
  std::optional<double> dt_dbattery_s_per_j;
  std::optional<double> dt_dmass_s_per_kg;
};

// What a build database records about its build, as written when it was created.
struct MapBuildRecord {
  std::string inputs_hash;
  std::string inputs_json;
};

class MapBuildStore {
 public:
  // The record of the build database at `path`, read without opening it as a build (nothing is
  // created or migrated): nullopt when there is no such file or it is not a build database.
  static std::optional<MapBuildRecord> read_record(const std::string& path);

  // Opens or creates the build file. `inputs_json` describes everything the points depend
  // on (track, car, rules, solver settings, grid); `inputs_hash` identifies it. Opening a file
  // that holds another build's points is refused, naming both hashes.
  MapBuildStore(const std::string& path, const std::string& inputs_hash,
                const std::string& inputs_json);

  const std::string& inputs_hash() const { return hash_; }
  std::string inputs_json();
  std::set<std::int64_t> stored_indices();
  std::size_t count();
  // Stores one finished point durably (its own transaction). A point already stored is kept:
  // results are deterministic, so the first one written is as good as any.
  void put(const MapPointRecord& point);
  std::vector<MapPointRecord> points();
  // Copies every point of another file of the same build (a shard) that is not stored here.
  // Returns how many were added.
  std::size_t merge_from(const std::string& other_path);
  std::string integrity_check() { return db_.integrity_check(); }

 private:
  Database db_;
  std::string hash_;
};

}  // namespace pitwall::storage
