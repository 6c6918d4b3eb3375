// Car fits: POST /v1/cars/fits starts a durable car_fit job (the fit takes from seconds to a
// few minutes: QSS refinement, then the lap NLP), answering 202 with the job; equal requests
// find the stored fit (200 when ready, 202 with its job while pending). The telemetry travels
// inline as CSV text, since a client cannot name the server's files. GET shows the fit: while
// pending its latest progress, when ready the use case's report (api/car_fit_use_case.hpp)
// with the fitted car and its provenance, when failed the error and the report of a fit that
// did not converge.
#include "api/car_fit_use_case.hpp"
#include "server/http_util.hpp"
#include "server/job_runner.hpp"
#include "server/objects.hpp"
#include "server/routes.hpp"

namespace pitwall::server {
namespace {

using nlohmann::json;

json pending_answer(Context& ctx, const std::string& job_id, const std::string& id) {
  const auto job = ctx.store.find_job(job_id);
  return {{"job", job ? job_json(*job) : json()}, {"fit_id", id}, {"url", "/v1/cars/fits/" + id}};
}

}  // namespace

void register_car_fit_routes(httplib::Server& http, Context& ctx) {
  add_route(http, ctx, Method::kPost, "/v1/cars/fits", "/v1/cars/fits",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const auto body = json_body(req);
              // Everything but the solve is checked here, so bad input is a 400 now, not a failed
              // job.
              api::check_car_fit_request(
                  api::car_fit_request_from_json(body, "request body", false), true);
              const auto id = inputs_hash_of("car_fit", body);
              if (auto o = ctx.store.find_object("car_fit", id); o && o->status != "failed") {
                if (o->status == "pending") {
                  const auto r = json::parse(o->result_json);
                  send_json(res, 202, pending_answer(ctx, r.value("job_id", ""), id));
                } else {
                  send_json(res, 200, object_json(*o));
                }
                return;
              }
              storage::ObjectRecord o;
              o.id = id;
              o.kind = "car_fit";
              o.inputs_hash = id;
              o.request_json = body.dump();
              const auto job_id = ctx.jobs->create("car_fit", id, {{"body", body}});
              o.status = "pending";
              o.result_json = json{{"job_id", job_id}}.dump();
              if (!ctx.store.insert_object(o)) {
                ctx.store.update_object("car_fit", id, "pending", o.result_json);
              }
              res.set_header("Location", "/v1/cars/fits/" + id);
              send_json(res, 202, pending_answer(ctx, job_id, id));
            });
  add_route(http, ctx, Method::kGet, "/v1/cars/fits/([0-9a-f]{1,64})", "/v1/cars/fits/{id}",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              auto o = ctx.store.find_object("car_fit", id);
              if (!o) not_found("car fit", id);
              send_json(res, 200, object_json(*o));
            });
}

}  // namespace pitwall::server
