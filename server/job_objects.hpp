#pragma once
// Stored objects computed by durable jobs (maps, car fits, post-evaluated plans and sweeps): one
// way to answer a request whose object exists, and one way to start the job for one that does
// not. Equal requests find the same object: 200 when it is ready, 202 with its job while it is
// pending; a failed object is computed again.
#include <functional>
#include <optional>
#include <string>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "server/context.hpp"
#include "storage/service_store.hpp"

namespace pitwall::server {

// Where a job's object is answered: its id under `id_key` (e.g. "map_id") and its URL.
struct JobObjectAddress {
  std::string kind;    // the object kind in the store ("map", "car_fit", "plan", ...)
  std::string id;      // the object's id
  std::string id_key;  // the answer's key for the id
  std::string url;     // GET URL of the object
};

// {job, <id_key>: id, url}: the answer while the object's job runs.
nlohmann::json job_answer(Context& ctx, const std::string& job_id, const JobObjectAddress& at);

// Answers from `stored` unless there is none or it failed (then false, nothing sent): 202 with
// its job while pending, else `send_ready`.
bool answer_stored_object(Context& ctx, httplib::Response& res,
                          const std::optional<storage::ObjectRecord>& stored,
                          const JobObjectAddress& at,
                          const std::function<void(const storage::ObjectRecord&)>& send_ready);

// Starts a `job_kind` job for the object, stores the object pending on it (replacing a failed
// one) and answers 202 with its Location.
void start_job_object(Context& ctx, httplib::Response& res, const JobObjectAddress& at,
                      const std::string& request_json, const std::string& job_kind,
                      const nlohmann::json& job_request);

}  // namespace pitwall::server
