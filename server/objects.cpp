#include "server/objects.hpp"

#include "api/content_hash.hpp"

namespace pitwall::server {

using nlohmann::json;

namespace {
json parse_or_null(const std::string& text) {
  return json::parse(text, nullptr, false).is_discarded() ? json() : json::parse(text);
}
}  // namespace

json object_json(const storage::ObjectRecord& o) {
  return {{"id", o.id},
          {"kind", o.kind},
          {"inputs_hash", o.inputs_hash},
          {"status", o.status},
          {"created_at", o.created_at},
          {"updated_at", o.updated_at},
          {"request", parse_or_null(o.request_json)},
          {"result", parse_or_null(o.result_json)}};
}

json job_json(const storage::JobRecord& j) {
  return {{"id", j.id},
          {"kind", j.kind},
          {"state", j.state},
          {"progress_pct", j.progress_pct},
          {"done", j.done},
          {"total", j.total},
          {"eta_s", j.eta_s ? json(*j.eta_s) : json()},
          {"result_url", j.result_url.empty() ? json() : json(j.result_url)},
          {"error", parse_or_null(j.error_json)},
          {"object_id", j.object_id},
          {"created_at", j.created_at},
          {"updated_at", j.updated_at}};
}

std::string inputs_hash_of(const std::string& kind, const json& request) {
  return api::content_hash(
      {{"kind", kind}, {"request", request}, {"software", "pitwall " PITWALL_VERSION}});
}

bool job_finished(const std::string& state) {
  return state == "succeeded" || state == "failed" || state == "cancelled";
}

}  // namespace pitwall::server
