#pragma once
// The HTTP service's database: one SQLite file (WAL, synchronous=FULL, see
// storage/database.hpp) holding every stored object (tracks, cars, regulation sets, laps, maps,
// plans, sweeps, MPC sessions, batches, car fits), the laps of MPC sessions, the items of batches
// and the durable jobs. Every object carries the hash of the inputs it was computed from; (kind,
// inputs_hash) is unique, so an equal request finds the stored object instead of a new one.
// Each write is one transaction committed before the call returns: an acknowledged write
// survives a SIGKILL. One connection, guarded by a mutex (HTTP threads and job threads share it).
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "storage/database.hpp"

namespace pitwall::storage {

struct ObjectRecord {
  std::string id;
  // track | car | regulations | lap | map | plan | sweep | mpc_session | batch | car_fit |
  // race_direct
  std::string kind;
  std::string inputs_hash;
  std::string status = "ready";  // ready | pending (a map being built, a plan being evaluated)
  std::string request_json = "{}";
  std::string result_json = "null";
  std::string created_at;  // RFC 3339, set by the database
  std::string updated_at;
};

struct JobRecord {
  std::string id;
  std::string kind;              // map_build | post_evaluation | batch | car_fit | race_direct
  std::string state = "queued";  // queued | running | succeeded | failed | cancelled
  double progress_pct = 0.0;
  std::int64_t done = 0;
  std::int64_t total = 0;
  std::optional<double> eta_s;
  std::string error_json = "null";  // a problem document when failed
  std::string request_json = "{}";  // what the job runner needs to (re)start it
  std::string object_id;            // the object the job computes
  std::string result_url;           // set when succeeded
  std::string created_at;
  std::string updated_at;
  std::string detail_json = "null";  // what it is doing now, when its kind says (JSON)
};

// Where a listing's page ended: the (created_at, id) of its last row.
struct ListCursor {
  std::string created_at;
  std::string id;
};

struct JobFilter {
  std::string state;  // empty: any
  std::string kind;
  std::int64_t limit = 100;
  std::optional<ListCursor> after;  // the jobs after (older than) this one
};

enum class DeleteOutcome { kDeleted, kNotFound, kJobRunning };

// What an Idempotency-Key names: the first request's answer (replayed), a request still being
// answered, another body, or nothing yet (claimed now for this request).
struct IdempotencyClaim {
  enum Outcome { kClaimed, kReplay, kInProgress, kOtherBody } outcome = kClaimed;
  int status = 0;
  std::string location;
  std::string response;
};

struct ChildRecord {  // an MPC session's lap or a batch's item
  std::string parent_id;
  std::int64_t n = 0;  // lap number or item index
  std::string kind;    // batch items: plan | sweep; MPC laps: "mpc_lap"
  std::string state = "done";
  std::string request_json = "{}";
  std::string result_json = "null";
  std::string object_id;
  std::string error_json = "null";
};

class ServiceStore {
 public:
  // `busy_timeout_ms`: how long a write waits for another process's lock before it fails
  // (Database::set_busy_timeout).
  explicit ServiceStore(const std::string& path, int busy_timeout_ms = 10'000);

  // Objects. insert_object returns false (and stores nothing) when an object of the same kind
  // with the same inputs_hash or id exists.
  bool insert_object(const ObjectRecord& object);
  std::optional<ObjectRecord> find_object(const std::string& kind, const std::string& id);
  std::optional<ObjectRecord> find_object_by_hash(const std::string& kind,
                                                  const std::string& inputs_hash);
  // Oldest first, by (created_at, id); `after`: those after that position (a page's cursor).
  std::vector<ObjectRecord> list_objects(const std::string& kind, std::int64_t limit,
                                         std::int64_t offset);
  std::vector<ObjectRecord> list_objects(const std::string& kind, std::int64_t limit,
                                         std::int64_t offset,
                                         const std::optional<ListCursor>& after);
  // Removes the object with its MPC laps or batch items, in one transaction, unless a queued
  // or running job computes it (kJobRunning: nothing removed). The listener is told.
  DeleteOutcome delete_object(const std::string& kind, const std::string& id);
  void update_object(const std::string& kind, const std::string& id, const std::string& status,
                     const std::string& result_json);
  // Called after every change of a stored object (update_object), once it is committed, so
  // that copies kept elsewhere (server/response_cache.hpp) are dropped. Set it before the
  // store is shared between threads.
  using ObjectListener = std::function<void(const std::string& kind, const std::string& id)>;
  void set_object_listener(ObjectListener listener) { object_listener_ = std::move(listener); }

  // Jobs.
  void insert_job(const JobRecord& job);
  std::optional<JobRecord> find_job(const std::string& id);
  std::vector<JobRecord> list_jobs(const JobFilter& filter);
  // Jobs not finished (queued or running), oldest first: re-queued at startup.
  std::vector<JobRecord> unfinished_jobs();
  // detail_json: what the job is doing now (a JSON document); nullopt keeps the stored one.
  void update_job_progress(const std::string& id, std::int64_t done, std::int64_t total,
                           double progress_pct, std::optional<double> eta_s,
                           const std::optional<std::string>& detail_json = std::nullopt);
  // Sets the state; a finished job (succeeded, failed, cancelled) is never changed again, so a
  // cancel that races with the end keeps whichever came first. Returns whether it changed.
  bool set_job_state(const std::string& id, const std::string& state,
                     const std::string& error_json = "null", const std::string& result_url = "");
  std::map<std::string, std::int64_t> job_counts_by_state();

  // MPC session laps and batch items.
  void put_child(const std::string& table, const ChildRecord& child);  // insert or replace
  std::vector<ChildRecord> children(const std::string& table, const std::string& parent_id);

  // Idempotency keys (per route): claim_idempotency_key first drops the keys older than
  // `expiry_s`, then answers what the key names, claiming it when it names nothing. The claim
  // is completed with the answer to replay, or released when the request stored nothing.
  IdempotencyClaim claim_idempotency_key(const std::string& route, const std::string& key,
                                         const std::string& body_hash, std::int64_t expiry_s);
  void complete_idempotency_key(const std::string& route, const std::string& key, int status,
                                const std::string& location, const std::string& response);
  void release_idempotency_key(const std::string& route, const std::string& key);

  std::string integrity_check();
  int schema_version();
  // Whether the database takes a write transaction within `wait_ms` (readiness; see
  // Database::can_begin_write).
  bool accepts_writes(int wait_ms);

 private:
  std::mutex mutex_;
  Database db_;
  ObjectListener object_listener_;
};

}  // namespace pitwall::storage
