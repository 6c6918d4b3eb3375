// MPC sessions: a race definition (a plan request body) and its initial plan; each POSTed lap
// measurement runs one shrinking-horizon MPC step in a worker (use case "mpc_lap":
// api/race_use_cases.hpp's mpc_lap_request_from_json and mpc_step) and answers the lap's
// targets and the updated plan. Sessions are stateful, so each POST /v1/mpc/sessions makes a
// new one (its inputs_hash is that of the definition); a retry that repeats its Idempotency-Key
// gets the session the first request made.
#include "api/race_use_cases.hpp"
#include "server/http_util.hpp"
#include "server/objects.hpp"
#include "server/references.hpp"
#include "server/routes.hpp"
#include "server/sync_compute.hpp"

namespace pitwall::server {

using nlohmann::json;

void register_mpc_routes(httplib::Server& http, Context& ctx) {
  add_route(
      http, ctx, Method::kPost, "/v1/mpc/sessions", "/v1/mpc/sessions",
      [&ctx](const httplib::Request& req, httplib::Response& res) {
        auto definition = json_body(req);
        if (definition.contains("post_evaluate") && definition["post_evaluate"] == true) {
          fail(400, "invalid-field", "The request has invalid fields",
               "post_evaluate is not available for MPC sessions");
        }
        auto resolved = definition;
        resolve_references(ctx, resolved);
        api::plan_request_from_json(resolved, "request body");
        UseCaseCall call;
        call.use_case = "plan";
        call.body = resolved;
        call.time_limit_s = ctx.config.sync_time_limit_s;
        const auto plan = run_use_case(ctx, call);
        require_solved("plan", plan);
        storage::ObjectRecord o;
        o.id = random_id();
        o.kind = "mpc_session";
        // Sessions are not shared: the stored hash is the definition's and the session's.
        o.inputs_hash = inputs_hash_of("mpc_session", definition) + ":" + o.id;
        o.request_json = definition.dump();
        o.result_json = json{{"definition", resolved}, {"plan", plan}, {"laps", 0}}.dump();
        ctx.store.insert_object(o);
        res.set_header("Location", "/v1/mpc/sessions/" + o.id);
        auto doc = object_json(*ctx.store.find_object("mpc_session", o.id));
        doc["inputs_hash"] = inputs_hash_of("mpc_session", definition);
        doc["result"].erase("definition");
        send_json(res, 201, doc);
      },
      Creates::kYes);
  add_route(http, ctx, Method::kDelete, "/v1/mpc/sessions/([0-9a-f]{1,64})",
            "/v1/mpc/sessions/{id}", [&ctx](const httplib::Request& req, httplib::Response& res) {
              delete_stored_object(ctx, res, "mpc_session", req.matches[1], "MPC session");
            });
  add_route(http, ctx, Method::kGet, "/v1/mpc/sessions/([0-9a-f]{1,64})", "/v1/mpc/sessions/{id}",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              auto o = ctx.store.find_object("mpc_session", id);
              if (!o) not_found("MPC session", id);
              auto doc = object_json(*o);
              doc["inputs_hash"] = o->inputs_hash.substr(0, o->inputs_hash.find(':'));
              doc["result"].erase("definition");
              json laps = json::array();
              for (const auto& c : ctx.store.children("mpc_laps", id)) {
                laps.push_back({{"lap", c.n},
                                {"measurement", json::parse(c.request_json)},
                                {"result", public_document(json::parse(c.result_json))}});
              }
              doc["laps"] = laps;
              send_json(res, 200, doc);
            });
  add_route(http, ctx, Method::kGet, "/v1/mpc/sessions/([0-9a-f]{1,64})/laps",
            "/v1/mpc/sessions/{id}/laps",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              if (!ctx.store.find_object("mpc_session", id)) not_found("MPC session", id);
              json laps = json::array();
              for (const auto& c : ctx.store.children("mpc_laps", id)) {
                laps.push_back({{"lap", c.n},
                                {"measurement", json::parse(c.request_json)},
                                {"result", public_document(json::parse(c.result_json))}});
              }
              send_json(res, 200, {{"items", laps}});
            });
  add_route(http, ctx, Method::kPost, "/v1/mpc/sessions/([0-9a-f]{1,64})/laps",
            "/v1/mpc/sessions/{id}/laps",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              const auto measurement = json_body(req);
              auto o = ctx.store.find_object("mpc_session", id);
              if (!o) not_found("MPC session", id);
              auto session = json::parse(o->result_json);
              // Validated here (unknown members refused, errors naming the measurement's own
              // members), so that bad input never takes a worker; the worker reads it the same way.
              api::mpc_lap_request_from_json(session["definition"], measurement, "request body");
              UseCaseCall call;
              call.use_case = "mpc_lap";
              call.body = {{"definition", session["definition"]}, {"measurement", measurement}};
              call.time_limit_s = ctx.config.sync_time_limit_s;
              const auto step = run_use_case(ctx, call);
              require_solved("mpc_step", step);
              storage::ChildRecord c;
              c.parent_id = id;
              c.n = measurement.value("lap", 0);
              c.kind = "mpc_lap";
              c.request_json = measurement.dump();
              c.result_json = step.dump();
              ctx.store.put_child("mpc_laps", c);
              session["plan"] = step.value("plan", json());
              session["laps"] = ctx.store.children("mpc_laps", id).size();
              ctx.store.update_object("mpc_session", id, "ready", session.dump());
              send_json(res, 200, public_document(step));
            });
}

}  // namespace pitwall::server
