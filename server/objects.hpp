#pragma once
// The response envelopes of stored objects and jobs (docs/service.md, the shared API contract):
//   object: {id, kind, inputs_hash, status, created_at, updated_at, request, result}
//   job:    {id, kind, state, progress_pct, done, total, eta_s, result_url, error, created_at,
//            updated_at}
// and the identity of a request: the SHA-256 of its kind, its canonical body and the software
// version, so equal requests find the stored object.
#include <string>

#include <nlohmann/json.hpp>

#include "storage/service_store.hpp"

namespace pitwall::server {

nlohmann::json object_json(const storage::ObjectRecord& o);
nlohmann::json job_json(const storage::JobRecord& j);
std::string inputs_hash_of(const std::string& kind, const nlohmann::json& request);
bool job_finished(const std::string& state);

}  // namespace pitwall::server
