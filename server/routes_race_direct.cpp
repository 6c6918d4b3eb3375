// Full-race solves: POST /v1/races/direct starts a durable race_direct job (the whole race as
// one minimum-time problem takes from seconds for a few laps to minutes for a race), answering
// 202 with the job; equal requests find the stored solve (200 when ready, 202 with its job while
// pending). GET shows it: while pending its latest progress (the outer iterations of the mass
// profile), when ready the use case's report (api/race_direct_use_case.hpp), when failed the
// error and the report of a solve that did not converge.
#include "api/race_direct_use_case.hpp"
#include "server/http_util.hpp"
#include "server/job_objects.hpp"
#include "server/objects.hpp"
#include "server/routes.hpp"

namespace pitwall::server {
namespace {

using nlohmann::json;

JobObjectAddress direct_address(const std::string& id) {
  return {"race_direct", id, "race_id", "/v1/races/direct/" + id};
}

}  // namespace

void register_race_direct_routes(httplib::Server& http, Context& ctx) {
  add_route(
      http, ctx, Method::kPost, "/v1/races/direct", "/v1/races/direct",
      [&ctx](const httplib::Request& req, httplib::Response& res) {
        const auto body = json_body(req);
        // The request's members are checked here, so bad input is a 400 now, not a failed
        // job; the race itself (maps, fuel load) is checked by the job's use case.
        api::direct_race_request_from_json(body, "request body");
        const auto at = direct_address(inputs_hash_of("race_direct", body));
        if (answer_stored_object(
                ctx, res, ctx.store.find_object("race_direct", at.id), at,
                [&](const storage::ObjectRecord& o) { send_json(res, 200, object_json(o)); }))
          return;
        start_job_object(ctx, res, at, body.dump(), "race_direct", {{"body", body}});
      },
      Creates::kYes);
  add_route(http, ctx, Method::kGet, "/v1/races/direct/([0-9a-f]{1,64})", "/v1/races/direct/{id}",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              auto o = ctx.store.find_object("race_direct", id);
              if (!o) not_found("full-race solve", id);
              send_object_text(req, res, json_text(object_json(*o)), o->status == "ready");
            });
  add_route(http, ctx, Method::kDelete, "/v1/races/direct/([0-9a-f]{1,64})",
            "/v1/races/direct/{id}", [&ctx](const httplib::Request& req, httplib::Response& res) {
              delete_stored_object(ctx, res, "race_direct", req.matches[1], "full-race solve");
            });
}

}  // namespace pitwall::server
