#pragma once
// The response envelopes of stored objects and jobs (docs/service.md, the shared API contract):
//   object: {id, kind, inputs_hash, status, created_at, updated_at, request, result}
//   job:    {id, kind, state, progress_pct, done, total, eta_s, result_url, error, created_at,
//            updated_at}
// and the identity of a request: the SHA-256 of its kind, its canonical body and the software
// version, so equal requests find the stored object.
#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "storage/service_store.hpp"

namespace pitwall::server {

// The envelope; its result goes through public_document.
nlohmann::json object_json(const storage::ObjectRecord& o);

// A use-case document as HTTP clients see it: the server's file paths are not theirs (and
// leak its layout), so a map's "file" (and a map build's "database") beside its "map_id" is
// dropped, and any other path under a private root (the database's files folder, the map
// cache, data/) becomes the file's stem, i.e. the id or built-in name the client sent. The
// CLI prints the documents unchanged: its files are the local user's own.
nlohmann::json public_document(nlohmann::json doc);
// The same for free text (a problem's detail, an error message from a use case): every path
// under a private root in `text` becomes its file's stem.
std::string hide_paths_in_text(std::string text);
// Registers a folder whose paths public_document hides (every server registers its own).
void add_private_root(const std::filesystem::path& dir);
// Changes whenever a root is added (server/response_cache.hpp drops the bodies made before).
std::uint64_t private_roots_version();
nlohmann::json job_json(const storage::JobRecord& j);
std::string inputs_hash_of(const std::string& kind, const nlohmann::json& request);
bool job_finished(const std::string& state);

}  // namespace pitwall::server
