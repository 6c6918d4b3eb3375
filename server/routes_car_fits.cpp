// Car fits: POST /v1/cars/fits starts a durable car_fit job (the fit takes from seconds to a
// few minutes: QSS refinement, then the lap NLP), answering 202 with the job; equal requests
// find the stored fit (200 when ready, 202 with its job while pending). The telemetry travels
// inline as CSV text, since a client cannot name the server's files. GET shows the fit: while
// pending its latest progress, when ready the use case's report (api/car_fit_use_case.hpp)
// with the fitted car and its provenance, when failed the error and the report of a fit that
// did not converge.
#include "api/car_fit_use_case.hpp"
#include "server/http_util.hpp"
#include "server/job_objects.hpp"
#include "server/objects.hpp"
#include "server/references.hpp"
#include "server/routes.hpp"

namespace pitwall::server {
namespace {

using nlohmann::json;

JobObjectAddress fit_address(const std::string& id) {
  return {"car_fit", id, "fit_id", "/v1/cars/fits/" + id};
}

}  // namespace

void register_car_fit_routes(httplib::Server& http, Context& ctx) {
  add_route(
      http, ctx, Method::kPost, "/v1/cars/fits", "/v1/cars/fits",
      [&ctx](const httplib::Request& req, httplib::Response& res) {
        const auto body = json_body(req);
        // Everything but the solve is checked here, so bad input is a 400 now, not a failed
        // job.
        api::check_car_fit_request(api::car_fit_request_from_json(body, "request body", false),
                                   true);
        // The fitted car's name is a stored name like a car's.
        if (body.contains("name")) check_stored_name(body["name"], "request body: name");
        const auto at = fit_address(inputs_hash_of("car_fit", body));
        if (answer_stored_object(
                ctx, res, ctx.store.find_object("car_fit", at.id), at,
                [&](const storage::ObjectRecord& o) { send_json(res, 200, object_json(o)); }))
          return;
        start_job_object(ctx, res, at, body.dump(), "car_fit", {{"body", body}});
      },
      Creates::kYes);
  add_route(http, ctx, Method::kGet, "/v1/cars/fits/([0-9a-f]{1,64})", "/v1/cars/fits/{id}",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              auto o = ctx.store.find_object("car_fit", id);
              if (!o) not_found("car fit", id);
              send_object_text(req, res, json_text(object_json(*o)), o->status == "ready");
            });
  add_route(http, ctx, Method::kDelete, "/v1/cars/fits/([0-9a-f]{1,64})", "/v1/cars/fits/{id}",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              delete_stored_object(ctx, res, "car_fit", req.matches[1], "car fit");
            });
}

}  // namespace pitwall::server
