#include "server/job_objects.hpp"

#include "server/http_util.hpp"
#include "server/job_runner.hpp"
#include "server/objects.hpp"

namespace pitwall::server {

using nlohmann::json;

json job_answer(Context& ctx, const std::string& job_id, const JobObjectAddress& at) {
  const auto job = ctx.store.find_job(job_id);
  return {{"job", job ? job_json(*job) : json()}, {at.id_key, at.id}, {"url", at.url}};
}

bool answer_stored_object(Context& ctx, httplib::Response& res,
                          const std::optional<storage::ObjectRecord>& stored,
                          const JobObjectAddress& at,
                          const std::function<void(const storage::ObjectRecord&)>& send_ready) {
  if (!stored || stored->status == "failed") return false;
  if (stored->status == "pending") {
    const auto r = json::parse(stored->result_json);
    send_json(res, 202, job_answer(ctx, r.value("job_id", ""), at));
  } else {
    send_ready(*stored);
  }
  return true;
}

void start_job_object(Context& ctx, httplib::Response& res, const JobObjectAddress& at,
                      const std::string& request_json, const std::string& job_kind,
                      const json& job_request) {
  storage::ObjectRecord o;
  o.id = at.id;
  o.kind = at.kind;
  o.inputs_hash = at.id;
  o.request_json = request_json;
  const auto job_id = ctx.jobs->create(job_kind, at.id, job_request);
  o.status = "pending";
  o.result_json = json{{"job_id", job_id}}.dump();
  if (!ctx.store.insert_object(o))
    ctx.store.update_object(at.kind, at.id, "pending", o.result_json);
  res.set_header("Location", at.url);
  send_json(res, 202, job_answer(ctx, job_id, at));
}

}  // namespace pitwall::server
