// Lap-time maps: a map is identified by the hash of its inputs (api/map_build.hpp). POST
// answers an existing map at once, else starts a map_build job (solve the grid in a worker,
// store every point, fit). GET shows status, metrics, ranges and provenance; download gives the
// map artifact; eval evaluates it at points (in a worker, like every computation).
#include <fstream>
#include <sstream>

#include "api/map_build.hpp"
#include "api/map_use_cases.hpp"
#include "api/service_requests.hpp"
#include "server/http_util.hpp"
#include "server/job_objects.hpp"
#include "server/objects.hpp"
#include "server/references.hpp"
#include "server/routes.hpp"
#include "server/sync_compute.hpp"

namespace pitwall::server {
namespace {

using nlohmann::json;

json inputs_json(const api::MapInputs& in) {
  return {{"track", in.track},        {"car", in.car},         {"regulations", in.regulations},
          {"grid", api::grid_of(in)}, {"variant", in.variant}, {"step_m", in.step_m}};
}

JobObjectAddress map_address(const std::string& id) {
  return {"map", id, "map_id", "/v1/maps/" + id};
}

}  // namespace

void register_map_routes(httplib::Server& http, Context& ctx) {
  add_route(
      http, ctx, Method::kPost, "/v1/maps", "/v1/maps",
      [&ctx](const httplib::Request& req, httplib::Response& res) {
        const auto body = json_body(req);
        auto resolved = body;
        resolve_references(ctx, resolved);
        const auto inputs = api::map_inputs_from_json(resolved, "request body");
        const auto id = api::resolve_map_inputs(inputs).id;
        const auto at = map_address(id);
        if (answer_stored_object(
                ctx, res, ctx.store.find_object("map", id), at,
                [&](const storage::ObjectRecord& o) { send_json(res, 200, object_json(o)); }))
          return;
        if (auto m = api::find_map(id)) {
          // Built before (the CLI, a shipped map): no solve.
          storage::ObjectRecord o;
          o.id = id;
          o.kind = "map";
          o.inputs_hash = id;
          o.request_json = body.dump();
          o.result_json = json{{"map", api::show_map(*m).document},
                               {"download_url", "/v1/maps/" + id + "/download"}}
                              .dump();
          if (!ctx.store.insert_object(o))
            ctx.store.update_object("map", id, "ready", o.result_json);
          send_json(res, 200, object_json(*ctx.store.find_object("map", id)));
          return;
        }
        start_job_object(ctx, res, at, body.dump(), "map_build", {{"inputs", inputs_json(inputs)}});
      });
  add_route(http, ctx, Method::kGet, "/v1/maps", "/v1/maps",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const auto limit = query_int(req, "limit", 50, 1, 1000);
              const auto offset = query_int(req, "offset", 0, 0, 1'000'000'000);
              json items = json::array();
              for (const auto& o : ctx.store.list_objects("map", limit, offset)) {
                auto v = object_json(o);
                v.erase("result");
                v["url"] = "/v1/maps/" + o.id;
                items.push_back(v);
              }
              send_json(res, 200, {{"items", items}, {"limit", limit}, {"offset", offset}});
            });
  add_route(http, ctx, Method::kGet, "/v1/maps/([0-9a-f]{1,64})", "/v1/maps/{id}",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              auto o = ctx.store.find_object("map", id);
              if (!o) not_found("map", id);
              send_json(res, 200, object_json(*o));
            });
  add_route(http, ctx, Method::kGet, "/v1/maps/([0-9a-f]{1,64})/download", "/v1/maps/{id}/download",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              auto o = ctx.store.find_object("map", id);
              if (!o || o->status != "ready") not_found("built map", id);
              auto m = api::find_map(id);
              if (!m) not_found("map artifact", id);
              std::ifstream in(m->path);
              std::ostringstream s;
              s << in.rdbuf();
              res.set_header("Content-Disposition",
                             "attachment; filename=\"map-" + id.substr(0, 16) + ".json\"");
              res.set_content(s.str(), "application/json");
            });
  add_route(http, ctx, Method::kPost, "/v1/maps/([0-9a-f]{1,64})/eval", "/v1/maps/{id}/eval",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              auto body = json_body(req);
              auto o = ctx.store.find_object("map", id);
              if (!o || o->status != "ready") not_found("built map", id);
              api::map_eval_request_from_json(body, "request body");
              body["map_id"] = id;
              UseCaseCall call;
              call.use_case = "map_eval";
              call.body = body;
              call.time_limit_s = ctx.config.sync_time_limit_s;
              send_json(res, 200, run_use_case(ctx, call));
            });
}

}  // namespace pitwall::server
