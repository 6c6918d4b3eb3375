#include "storage/map_build_store.hpp"

#include <filesystem>

namespace pitwall::storage {
namespace {

const std::vector<Migration> kMigrations = {
    {1, R"sql(
CREATE TABLE build (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  inputs_hash TEXT NOT NULL,
  inputs_json TEXT NOT NULL
);
CREATE TABLE points (
  grid_index INTEGER PRIMARY KEY,
  dataset TEXT NOT NULL CHECK (dataset IN ('nominal', 'battery')),
  fuel_j REAL NOT NULL,
  battery_delta_j REAL NOT NULL,
  mass_kg REAL NOT NULL,
  battery_init_j REAL NOT NULL,
  status TEXT NOT NULL,
  reason TEXT NOT NULL,
  lap_time_s REAL,
  iterations INTEGER NOT NULL,
  solve_time_s REAL NOT NULL,
  stored_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);
)sql"},
    // The sensitivities dT/dΔE_f, dT/dΔE_b, dT/dm, which a gradient-enhanced fit uses. Points
    // stored before have none (NULL) and are fitted by their lap time alone.
    {2, R"sql(
ALTER TABLE points ADD COLUMN dt_dfuel_s_per_j REAL;
ALTER TABLE points ADD COLUMN dt_dbattery_s_per_j REAL;
ALTER TABLE points ADD COLUMN dt_dmass_s_per_kg REAL;
)sql"},
};

constexpr const char* kPointColumns =
    "grid_index, dataset, fuel_j, battery_delta_j, mass_kg, battery_init_j, status, reason, "
    "lap_time_s, iterations, solve_time_s, dt_dfuel_s_per_j, dt_dbattery_s_per_j, "
    "dt_dmass_s_per_kg";

MapPointRecord read_point(const Statement& s) {
  MapPointRecord p;
  p.index = s.column_int(0);
  p.dataset = s.column_text(1);
  p.fuel_j = s.column_double(2);
  p.battery_delta_j = s.column_double(3);
  p.mass_kg = s.column_double(4);
  p.battery_init_j = s.column_double(5);
  p.status = s.column_text(6);
  p.reason = s.column_text(7);
  p.lap_time_s = s.column_optional_double(8);
  p.iterations = s.column_int(9);
  p.solve_time_s = s.column_double(10);
  p.dt_dfuel_s_per_j = s.column_optional_double(11);
  p.dt_dbattery_s_per_j = s.column_optional_double(12);
  p.dt_dmass_s_per_kg = s.column_optional_double(13);
  return p;
}

std::string stored_hash(Database& db) {
  auto s = db.prepare("SELECT inputs_hash FROM build WHERE id = 1");
  return s.step() ? s.column_text(0) : std::string();
}

}  // namespace

MapBuildStore::MapBuildStore(const std::string& path, const std::string& inputs_hash,
                             const std::string& inputs_json)
    : db_(path, kMigrations), hash_(inputs_hash) {
  Database::Transaction tx(db_);
  const auto existing = stored_hash(db_);
  if (existing.empty()) {
    db_.prepare("INSERT INTO build (id, inputs_hash, inputs_json) VALUES (1, ?, ?)")
        .bind(1, inputs_hash)
        .bind(2, inputs_json)
        .run();
  } else if (existing != inputs_hash) {
    throw StorageError(path + " belongs to map build " + existing + ", not " + inputs_hash +
                       ": use another file or the same inputs");
  }
  tx.commit();
}

std::optional<MapBuildRecord> MapBuildStore::read_record(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  try {
    Database db(path);
    auto s = db.prepare("SELECT inputs_hash, inputs_json FROM build WHERE id = 1");
    if (!s.step()) return std::nullopt;
    return MapBuildRecord{s.column_text(0), s.column_text(1)};
  } catch (const StorageError&) {
    return std::nullopt;  // not SQLite, or no build table
  }
}

std::string MapBuildStore::inputs_json() {
  auto s = db_.prepare("SELECT inputs_json FROM build WHERE id = 1");
  return s.step() ? s.column_text(0) : std::string();
}

std::set<std::int64_t> MapBuildStore::stored_indices() {
  std::set<std::int64_t> out;
  auto s = db_.prepare("SELECT grid_index FROM points");
  while (s.step()) out.insert(s.column_int(0));
  return out;
}

std::size_t MapBuildStore::count() {
  auto s = db_.prepare("SELECT count(*) FROM points");
  s.step();
  return static_cast<std::size_t>(s.column_int(0));
}

void MapBuildStore::put(const MapPointRecord& p) {
  db_.prepare(std::string("INSERT OR IGNORE INTO points (") + kPointColumns +
              ") VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
      .bind(1, p.index)
      .bind(2, p.dataset)
      .bind(3, p.fuel_j)
      .bind(4, p.battery_delta_j)
      .bind(5, p.mass_kg)
      .bind(6, p.battery_init_j)
      .bind(7, p.status)
      .bind(8, p.reason)
      .bind(9, p.lap_time_s)
      .bind(10, p.iterations)
      .bind(11, p.solve_time_s)
      .bind(12, p.dt_dfuel_s_per_j)
      .bind(13, p.dt_dbattery_s_per_j)
      .bind(14, p.dt_dmass_s_per_kg)
      .run();
}

std::vector<MapPointRecord> MapBuildStore::points() {
  std::vector<MapPointRecord> out;
  auto s = db_.prepare(std::string("SELECT ") + kPointColumns + " FROM points ORDER BY grid_index");
  while (s.step()) out.push_back(read_point(s));
  return out;
}

std::size_t MapBuildStore::merge_from(const std::string& other_path) {
  if (!std::filesystem::exists(other_path)) throw StorageError("no such shard file: " + other_path);
  // Open the shard through the same class, so its schema and build hash are checked first.
  MapBuildStore other(other_path, hash_, inputs_json());
  const auto before = count();
  Database::Transaction tx(db_);
  for (const auto& p : other.points()) put(p);
  tx.commit();
  return count() - before;
}

}  // namespace pitwall::storage
