#include "storage/service_store.hpp"

#include <stdexcept>

namespace pitwall::storage {
namespace {

// Schema versions of the service database. Append, never edit a released one.
const std::vector<Migration> kMigrations = {
    {1, R"sql(
CREATE TABLE objects (
  id TEXT NOT NULL,
  kind TEXT NOT NULL CHECK (kind IN ('track', 'car', 'regulations', 'lap', 'map', 'plan',
                                     'sweep', 'mpc_session', 'batch')),
  inputs_hash TEXT NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('ready', 'pending', 'failed')),
  request_json TEXT NOT NULL,
  result_json TEXT NOT NULL,
  created_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  updated_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  PRIMARY KEY (kind, id),
  UNIQUE (kind, inputs_hash)
);
CREATE TABLE jobs (
  id TEXT PRIMARY KEY,
  kind TEXT NOT NULL CHECK (kind IN ('map_build', 'post_evaluation', 'batch')),
  state TEXT NOT NULL CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  progress_pct REAL NOT NULL DEFAULT 0,
  done INTEGER NOT NULL DEFAULT 0,
  total INTEGER NOT NULL DEFAULT 0,
  eta_s REAL,
  error_json TEXT NOT NULL DEFAULT 'null',
  request_json TEXT NOT NULL,
  object_id TEXT NOT NULL,
  result_url TEXT NOT NULL DEFAULT '',
  created_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  updated_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);
CREATE INDEX jobs_by_state ON jobs (state, created_at);
CREATE TABLE mpc_laps (
  parent_id TEXT NOT NULL,
  n INTEGER NOT NULL,
  kind TEXT NOT NULL,
  state TEXT NOT NULL,
  request_json TEXT NOT NULL,
  result_json TEXT NOT NULL,
  object_id TEXT NOT NULL,
  error_json TEXT NOT NULL,
  PRIMARY KEY (parent_id, n)
);
CREATE TABLE batch_items (
  parent_id TEXT NOT NULL,
  n INTEGER NOT NULL,
  kind TEXT NOT NULL,
  state TEXT NOT NULL,
  request_json TEXT NOT NULL,
  result_json TEXT NOT NULL,
  object_id TEXT NOT NULL,
  error_json TEXT NOT NULL,
  PRIMARY KEY (parent_id, n)
);
)sql"},
    // Car fits (POST /v1/cars/fits): an object kind and a job kind. SQLite cannot change a
    // CHECK constraint in place, so both tables are rebuilt with the same columns.
    {2, R"sql(
CREATE TABLE objects_v2 (
  id TEXT NOT NULL,
  kind TEXT NOT NULL CHECK (kind IN ('track', 'car', 'regulations', 'lap', 'map', 'plan',
                                     'sweep', 'mpc_session', 'batch', 'car_fit')),
  inputs_hash TEXT NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('ready', 'pending', 'failed')),
  request_json TEXT NOT NULL,
  result_json TEXT NOT NULL,
  created_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  updated_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  PRIMARY KEY (kind, id),
  UNIQUE (kind, inputs_hash)
);
INSERT INTO objects_v2 (id, kind, inputs_hash, status, request_json, result_json, created_at,
                        updated_at)
  SELECT id, kind, inputs_hash, status, request_json, result_json, created_at, updated_at
  FROM objects;
DROP TABLE objects;
ALTER TABLE objects_v2 RENAME TO objects;
CREATE TABLE jobs_v2 (
  id TEXT PRIMARY KEY,
  kind TEXT NOT NULL CHECK (kind IN ('map_build', 'post_evaluation', 'batch', 'car_fit')),
  state TEXT NOT NULL CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  progress_pct REAL NOT NULL DEFAULT 0,
  done INTEGER NOT NULL DEFAULT 0,
  total INTEGER NOT NULL DEFAULT 0,
  eta_s REAL,
  error_json TEXT NOT NULL DEFAULT 'null',
  request_json TEXT NOT NULL,
  object_id TEXT NOT NULL,
  result_url TEXT NOT NULL DEFAULT '',
  created_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  updated_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);
INSERT INTO jobs_v2 (id, kind, state, progress_pct, done, total, eta_s, error_json,
                     request_json, object_id, result_url, created_at, updated_at)
  SELECT id, kind, state, progress_pct, done, total, eta_s, error_json, request_json,
         object_id, result_url, created_at, updated_at
  FROM jobs;
DROP TABLE jobs;
ALTER TABLE jobs_v2 RENAME TO jobs;
CREATE INDEX jobs_by_state ON jobs (state, created_at);
)sql"},
    // Full-race solves (POST /v1/races/direct): an object kind and a job kind, as for car fits.
    {3, R"sql(
CREATE TABLE objects_v2 (
  id TEXT NOT NULL,
  kind TEXT NOT NULL CHECK (kind IN ('track', 'car', 'regulations', 'lap', 'map', 'plan',
                                     'sweep', 'mpc_session', 'batch', 'car_fit',
                                     'race_direct')),
  inputs_hash TEXT NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('ready', 'pending', 'failed')),
  request_json TEXT NOT NULL,
  result_json TEXT NOT NULL,
  created_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  updated_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  PRIMARY KEY (kind, id),
  UNIQUE (kind, inputs_hash)
);
INSERT INTO objects_v2 (id, kind, inputs_hash, status, request_json, result_json, created_at,
                        updated_at)
  SELECT id, kind, inputs_hash, status, request_json, result_json, created_at, updated_at
  FROM objects;
DROP TABLE objects;
ALTER TABLE objects_v2 RENAME TO objects;
CREATE TABLE jobs_v2 (
  id TEXT PRIMARY KEY,
  kind TEXT NOT NULL CHECK (kind IN ('map_build', 'post_evaluation', 'batch', 'car_fit',
                                   'race_direct')),
  state TEXT NOT NULL CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  progress_pct REAL NOT NULL DEFAULT 0,
  done INTEGER NOT NULL DEFAULT 0,
  total INTEGER NOT NULL DEFAULT 0,
  eta_s REAL,
  error_json TEXT NOT NULL DEFAULT 'null',
  request_json TEXT NOT NULL,
  object_id TEXT NOT NULL,
  result_url TEXT NOT NULL DEFAULT '',
  created_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  updated_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);
INSERT INTO jobs_v2 (id, kind, state, progress_pct, done, total, eta_s, error_json,
                     request_json, object_id, result_url, created_at, updated_at)
  SELECT id, kind, state, progress_pct, done, total, eta_s, error_json, request_json,
         object_id, result_url, created_at, updated_at
  FROM jobs;
DROP TABLE jobs;
ALTER TABLE jobs_v2 RENAME TO jobs;
CREATE INDEX jobs_by_state ON jobs (state, created_at);
)sql"},
    // What a running job is doing now (an NLP's iterate, a fit's stage), for its event stream.
    {4, R"sql(
ALTER TABLE jobs ADD COLUMN detail_json TEXT NOT NULL DEFAULT 'null';
)sql"},
    // Idempotency keys of POSTs that create (the Idempotency-Key header): the answer given to
    // the first request, replayed to its retries; status 0 while that request is being answered.
    // The listings page by (created_at, id): indexes for the keyset cursors.
    {5, R"sql(
CREATE TABLE idempotency_keys (
  route TEXT NOT NULL,
  key TEXT NOT NULL,
  body_hash TEXT NOT NULL,
  status INTEGER NOT NULL DEFAULT 0,
  location TEXT NOT NULL DEFAULT '',
  response TEXT NOT NULL DEFAULT '',
  created_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  PRIMARY KEY (route, key)
);
CREATE INDEX idempotency_keys_by_age ON idempotency_keys (created_at);
CREATE INDEX objects_by_kind_created ON objects (kind, created_at, id);
CREATE INDEX jobs_by_created ON jobs (created_at, id);
)sql"},
};

constexpr const char* kObjectColumns =
    "id, kind, inputs_hash, status, request_json, result_json, created_at, updated_at";
constexpr const char* kJobColumns =
    "id, kind, state, progress_pct, done, total, eta_s, error_json, request_json, object_id, "
    "result_url, created_at, updated_at, detail_json";

ObjectRecord read_object(const Statement& s) {
  ObjectRecord o;
  o.id = s.column_text(0);
  o.kind = s.column_text(1);
  o.inputs_hash = s.column_text(2);
  o.status = s.column_text(3);
  o.request_json = s.column_text(4);
  o.result_json = s.column_text(5);
  o.created_at = s.column_text(6);
  o.updated_at = s.column_text(7);
  return o;
}

JobRecord read_job(const Statement& s) {
  JobRecord j;
  j.id = s.column_text(0);
  j.kind = s.column_text(1);
  j.state = s.column_text(2);
  j.progress_pct = s.column_double(3);
  j.done = s.column_int(4);
  j.total = s.column_int(5);
  j.eta_s = s.column_optional_double(6);
  j.error_json = s.column_text(7);
  j.request_json = s.column_text(8);
  j.object_id = s.column_text(9);
  j.result_url = s.column_text(10);
  j.created_at = s.column_text(11);
  j.updated_at = s.column_text(12);
  j.detail_json = s.column_text(13);
  return j;
}

// Child tables are named by the caller; only these two exist (never a user string in SQL).
const std::string& child_table(const std::string& table) {
  static const std::string mpc = "mpc_laps", batch = "batch_items";
  if (table == mpc) return mpc;
  if (table == batch) return batch;
  throw std::invalid_argument("ServiceStore: no child table '" + table + "'");
}

}  // namespace

ServiceStore::ServiceStore(const std::string& path, int busy_timeout_ms) : db_(path, kMigrations) {
  db_.set_busy_timeout(busy_timeout_ms);
  // A key claimed by a request the server never answered (it was killed meanwhile) is free.
  db_.exec("DELETE FROM idempotency_keys WHERE status = 0");
}

bool ServiceStore::insert_object(const ObjectRecord& o) {
  std::lock_guard lock(mutex_);
  Database::Transaction tx(db_);
  auto exists =
      db_.prepare("SELECT 1 FROM objects WHERE kind = ? AND (id = ? OR inputs_hash = ?) LIMIT 1");
  exists.bind(1, o.kind).bind(2, o.id).bind(3, o.inputs_hash);
  if (exists.step()) return false;
  db_.prepare(
         "INSERT INTO objects (id, kind, inputs_hash, status, request_json, result_json) "
         "VALUES (?, ?, ?, ?, ?, ?)")
      .bind(1, o.id)
      .bind(2, o.kind)
      .bind(3, o.inputs_hash)
      .bind(4, o.status)
      .bind(5, o.request_json)
      .bind(6, o.result_json)
      .run();
  tx.commit();
  return true;
}

std::optional<ObjectRecord> ServiceStore::find_object(const std::string& kind,
                                                      const std::string& id) {
  std::lock_guard lock(mutex_);
  auto s = db_.prepare(std::string("SELECT ") + kObjectColumns +
                       " FROM objects WHERE kind = ? AND id = ?");
  s.bind(1, kind).bind(2, id);
  if (!s.step()) return std::nullopt;
  return read_object(s);
}

std::optional<ObjectRecord> ServiceStore::find_object_by_hash(const std::string& kind,
                                                              const std::string& inputs_hash) {
  std::lock_guard lock(mutex_);
  auto s = db_.prepare(std::string("SELECT ") + kObjectColumns +
                       " FROM objects WHERE kind = ? AND inputs_hash = ?");
  s.bind(1, kind).bind(2, inputs_hash);
  if (!s.step()) return std::nullopt;
  return read_object(s);
}

std::vector<ObjectRecord> ServiceStore::list_objects(const std::string& kind, std::int64_t limit,
                                                     std::int64_t offset) {
  return list_objects(kind, limit, offset, std::nullopt);
}

std::vector<ObjectRecord> ServiceStore::list_objects(const std::string& kind, std::int64_t limit,
                                                     std::int64_t offset,
                                                     const std::optional<ListCursor>& after) {
  std::lock_guard lock(mutex_);
  // Keyset order: (created_at, id) only grows for new objects, so a cursor never skips or
  // repeats one when others are created meanwhile.
  auto s = db_.prepare(std::string("SELECT ") + kObjectColumns +
                       " FROM objects WHERE kind = ? AND (? = 0 OR created_at > ? OR "
                       "(created_at = ? AND id > ?)) ORDER BY created_at, id LIMIT ? OFFSET ?");
  const auto at = after.value_or(ListCursor{});
  s.bind(1, kind)
      .bind(2, after ? 1 : 0)
      .bind(3, at.created_at)
      .bind(4, at.created_at)
      .bind(5, at.id)
      .bind(6, limit)
      .bind(7, offset);
  std::vector<ObjectRecord> out;
  while (s.step()) out.push_back(read_object(s));
  return out;
}

DeleteOutcome ServiceStore::delete_object(const std::string& kind, const std::string& id) {
  {
    std::lock_guard lock(mutex_);
    Database::Transaction tx(db_);
    auto exists = db_.prepare("SELECT 1 FROM objects WHERE kind = ? AND id = ?");
    exists.bind(1, kind).bind(2, id);
    if (!exists.step()) return DeleteOutcome::kNotFound;
    auto busy = db_.prepare(
        "SELECT 1 FROM jobs WHERE object_id = ? AND state IN ('queued', 'running') LIMIT 1");
    busy.bind(1, id);
    if (busy.step()) return DeleteOutcome::kJobRunning;
    // An MPC session's laps and a batch's items go with it, in the same transaction.
    if (kind == "mpc_session")
      db_.prepare("DELETE FROM mpc_laps WHERE parent_id = ?").bind(1, id).run();
    if (kind == "batch")
      db_.prepare("DELETE FROM batch_items WHERE parent_id = ?").bind(1, id).run();
    db_.prepare("DELETE FROM objects WHERE kind = ? AND id = ?").bind(1, kind).bind(2, id).run();
    tx.commit();
  }
  if (object_listener_) object_listener_(kind, id);
  return DeleteOutcome::kDeleted;
}

void ServiceStore::update_object(const std::string& kind, const std::string& id,
                                 const std::string& status, const std::string& result_json) {
  {
    std::lock_guard lock(mutex_);
    db_.prepare(
           "UPDATE objects SET status = ?, result_json = ?, "
           "updated_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE kind = ? AND id = ?")
        .bind(1, status)
        .bind(2, result_json)
        .bind(3, kind)
        .bind(4, id)
        .run();
  }
  if (object_listener_) object_listener_(kind, id);
}

void ServiceStore::insert_job(const JobRecord& j) {
  std::lock_guard lock(mutex_);
  db_.prepare(
         "INSERT INTO jobs (id, kind, state, progress_pct, done, total, eta_s, error_json, "
         "request_json, object_id, result_url) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
      .bind(1, j.id)
      .bind(2, j.kind)
      .bind(3, j.state)
      .bind(4, j.progress_pct)
      .bind(5, j.done)
      .bind(6, j.total)
      .bind(7, j.eta_s)
      .bind(8, j.error_json)
      .bind(9, j.request_json)
      .bind(10, j.object_id)
      .bind(11, j.result_url)
      .run();
}

std::optional<JobRecord> ServiceStore::find_job(const std::string& id) {
  std::lock_guard lock(mutex_);
  auto s = db_.prepare(std::string("SELECT ") + kJobColumns + " FROM jobs WHERE id = ?");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return read_job(s);
}

std::vector<JobRecord> ServiceStore::list_jobs(const JobFilter& f) {
  std::lock_guard lock(mutex_);
  // Newest first; a cursor continues with the older ones (new jobs come before it).
  auto s = db_.prepare(std::string("SELECT ") + kJobColumns +
                       " FROM jobs WHERE (? = '' OR state = ?) AND (? = '' OR kind = ?) "
                       "AND (? = 0 OR created_at < ? OR (created_at = ? AND id > ?)) "
                       "ORDER BY created_at DESC, id LIMIT ?");
  const auto at = f.after.value_or(ListCursor{});
  s.bind(1, f.state)
      .bind(2, f.state)
      .bind(3, f.kind)
      .bind(4, f.kind)
      .bind(5, f.after ? 1 : 0)
      .bind(6, at.created_at)
      .bind(7, at.created_at)
      .bind(8, at.id)
      .bind(9, f.limit);
  std::vector<JobRecord> out;
  while (s.step()) out.push_back(read_job(s));
  return out;
}

std::vector<JobRecord> ServiceStore::unfinished_jobs() {
  std::lock_guard lock(mutex_);
  auto s = db_.prepare(std::string("SELECT ") + kJobColumns +
                       " FROM jobs WHERE state IN ('queued', 'running') ORDER BY created_at, id");
  std::vector<JobRecord> out;
  while (s.step()) out.push_back(read_job(s));
  return out;
}

void ServiceStore::update_job_progress(const std::string& id, std::int64_t done, std::int64_t total,
                                       double progress_pct, std::optional<double> eta_s,
                                       const std::optional<std::string>& detail_json) {
  std::lock_guard lock(mutex_);
  Statement st = db_.prepare(
      "UPDATE jobs SET done = ?, total = ?, progress_pct = ?, eta_s = ?, "
      "detail_json = COALESCE(?, detail_json), "
      "updated_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = ?");
  st.bind(1, done).bind(2, total).bind(3, progress_pct).bind(4, eta_s).bind(6, id);
  if (detail_json)
    st.bind(5, *detail_json);
  else
    st.bind_null(5);
  st.run();
}

bool ServiceStore::set_job_state(const std::string& id, const std::string& state,
                                 const std::string& error_json, const std::string& result_url) {
  std::lock_guard lock(mutex_);
  Database::Transaction tx(db_);
  auto s = db_.prepare("SELECT state FROM jobs WHERE id = ?");
  s.bind(1, id);
  if (!s.step()) return false;
  const auto current = s.column_text(0);
  if (current == "succeeded" || current == "failed" || current == "cancelled") return false;
  db_.prepare(
         "UPDATE jobs SET state = ?, error_json = ?, result_url = ?, "
         "progress_pct = CASE WHEN ? = 'succeeded' THEN 100 ELSE progress_pct END, "
         "eta_s = CASE WHEN ? IN ('queued', 'running') THEN eta_s ELSE NULL END, "
         "updated_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = ?")
      .bind(1, state)
      .bind(2, error_json)
      .bind(3, result_url)
      .bind(4, state)
      .bind(5, state)
      .bind(6, id)
      .run();
  tx.commit();
  return true;
}

std::map<std::string, std::int64_t> ServiceStore::job_counts_by_state() {
  std::lock_guard lock(mutex_);
  std::map<std::string, std::int64_t> out;
  for (const char* st : {"queued", "running", "succeeded", "failed", "cancelled"}) out[st] = 0;
  auto s = db_.prepare("SELECT state, count(*) FROM jobs GROUP BY state");
  while (s.step()) out[s.column_text(0)] = s.column_int(1);
  return out;
}

void ServiceStore::put_child(const std::string& table, const ChildRecord& c) {
  std::lock_guard lock(mutex_);
  db_.prepare("INSERT OR REPLACE INTO " + child_table(table) +
              " (parent_id, n, kind, state, request_json, result_json, object_id, error_json) "
              "VALUES (?, ?, ?, ?, ?, ?, ?, ?)")
      .bind(1, c.parent_id)
      .bind(2, c.n)
      .bind(3, c.kind)
      .bind(4, c.state)
      .bind(5, c.request_json)
      .bind(6, c.result_json)
      .bind(7, c.object_id)
      .bind(8, c.error_json)
      .run();
}

std::vector<ChildRecord> ServiceStore::children(const std::string& table,
                                                const std::string& parent_id) {
  std::lock_guard lock(mutex_);
  auto s = db_.prepare(
      "SELECT parent_id, n, kind, state, request_json, result_json, object_id, error_json FROM " +
      child_table(table) + " WHERE parent_id = ? ORDER BY n");
  s.bind(1, parent_id);
  std::vector<ChildRecord> out;
  while (s.step()) {
    ChildRecord c;
    c.parent_id = s.column_text(0);
    c.n = s.column_int(1);
    c.kind = s.column_text(2);
    c.state = s.column_text(3);
    c.request_json = s.column_text(4);
    c.result_json = s.column_text(5);
    c.object_id = s.column_text(6);
    c.error_json = s.column_text(7);
    out.push_back(std::move(c));
  }
  return out;
}

IdempotencyClaim ServiceStore::claim_idempotency_key(const std::string& route,
                                                     const std::string& key,
                                                     const std::string& body_hash,
                                                     std::int64_t expiry_s) {
  std::lock_guard lock(mutex_);
  Database::Transaction tx(db_);
  db_.prepare(
         "DELETE FROM idempotency_keys WHERE created_at < "
         "strftime('%Y-%m-%dT%H:%M:%fZ', 'now', '-' || ? || ' seconds')")
      .bind(1, expiry_s)
      .run();
  auto s = db_.prepare(
      "SELECT body_hash, status, location, response FROM idempotency_keys "
      "WHERE route = ? AND key = ?");
  s.bind(1, route).bind(2, key);
  IdempotencyClaim claim;
  if (s.step()) {
    claim.status = static_cast<int>(s.column_int(1));
    claim.location = s.column_text(2);
    claim.response = s.column_text(3);
    claim.outcome = s.column_text(0) != body_hash ? IdempotencyClaim::kOtherBody
                    : claim.status == 0           ? IdempotencyClaim::kInProgress
                                                  : IdempotencyClaim::kReplay;
    return claim;
  }
  db_.prepare("INSERT INTO idempotency_keys (route, key, body_hash) VALUES (?, ?, ?)")
      .bind(1, route)
      .bind(2, key)
      .bind(3, body_hash)
      .run();
  tx.commit();
  claim.outcome = IdempotencyClaim::kClaimed;
  return claim;
}

void ServiceStore::complete_idempotency_key(const std::string& route, const std::string& key,
                                            int status, const std::string& location,
                                            const std::string& response) {
  std::lock_guard lock(mutex_);
  db_.prepare(
         "UPDATE idempotency_keys SET status = ?, location = ?, response = ? "
         "WHERE route = ? AND key = ?")
      .bind(1, status)
      .bind(2, location)
      .bind(3, response)
      .bind(4, route)
      .bind(5, key)
      .run();
}

void ServiceStore::release_idempotency_key(const std::string& route, const std::string& key) {
  std::lock_guard lock(mutex_);
  db_.prepare("DELETE FROM idempotency_keys WHERE route = ? AND key = ? AND status = 0")
      .bind(1, route)
      .bind(2, key)
      .run();
}

std::string ServiceStore::integrity_check() {
  std::lock_guard lock(mutex_);
  return db_.integrity_check();
}

int ServiceStore::schema_version() {
  std::lock_guard lock(mutex_);
  return db_.schema_version();
}

bool ServiceStore::accepts_writes(int wait_ms) {
  std::lock_guard lock(mutex_);
  return db_.can_begin_write(wait_ms);
}

}  // namespace pitwall::storage
