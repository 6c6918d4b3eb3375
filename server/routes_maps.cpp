// Lap-time maps: a map is identified by the hash of its inputs (api/map_build.hpp). POST
// answers an existing map at once, else starts a map_build job (solve the grid in a worker,
// store every point, fit; with "adaptive", the adaptive build of api/map_adaptive_build.hpp,
// whose id is the hash of its inputs and design). GET shows status, metrics, ranges and provenance;
// download gives the map artifact; eval evaluates it at points (in a worker, like every
// computation).
#include <algorithm>
#include <fstream>
#include <optional>
#include <sstream>

#include "api/map_adaptive_build.hpp"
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

// An adaptive build's options as its job runs them (the body's, with the defaults filled in).
json adaptive_json(const api::AdaptiveBuildRequest& a) {
  return {{"target_rmse_s", a.target_rmse_s},
          {"max_solves", a.max_solves},
          {"validation_grid", a.validation_grid.empty() ? json() : json(a.validation_grid)}};
}

JobObjectAddress map_address(const std::string& id) {
  return {"map", id, "map_id", "/v1/maps/" + id};
}

// A built map's result: its document (metrics, ranges, provenance) and where to download it.
json map_result(const api::StoredMap& m) {
  return {{"map", api::show_map(m).document}, {"download_url", "/v1/maps/" + m.id + "/download"}};
}

// The shipped map with this id (data/maps), if it is one.
std::optional<api::StoredMap> shipped_map(const std::string& id) {
  for (auto& m : api::shipped_maps()) {
    if (m.id == id) return std::move(m);
  }
  return std::nullopt;
}

// Whether the map is built: stored and ready, or shipped.
bool built_map(Context& ctx, const std::string& id) {
  const auto o = ctx.store.find_object("map", id);
  return o ? o->status == "ready" : static_cast<bool>(shipped_map(id));
}

// A shipped map as a stored object's envelope: id = inputs_hash = its map id, the file's
// times, no request, `builtin: true`; `with_result` false for the listing (with its url).
json builtin_map_json(const api::StoredMap& m, bool with_result) {
  const auto stamp = file_time_text(m.path);
  json doc = {{"id", m.id},          {"kind", "map"},     {"builtin", true},
              {"inputs_hash", m.id}, {"status", "ready"}, {"created_at", stamp},
              {"updated_at", stamp}, {"request", nullptr}};
  doc["name"] = m.path.stem().string();  // the shipped file's name, e.g. bahrain-default
  if (with_result) {
    doc["result"] = public_document(map_result(m));
  } else {
    doc["url"] = "/v1/maps/" + m.id;
  }
  return doc;
}

}  // namespace

void register_map_routes(httplib::Server& http, Context& ctx) {
  add_route(
      http, ctx, Method::kPost, "/v1/maps", "/v1/maps",
      [&ctx](const httplib::Request& req, httplib::Response& res) {
        const auto body = json_body(req);
        auto resolved = body;
        resolve_references(ctx, resolved);
        const auto request = api::map_request_from_json(resolved, "request body");
        const auto& inputs = request.inputs;
        const auto id = request.adaptive
                            ? api::resolve_adaptive_inputs(inputs, request.adaptive->design).id
                            : api::resolve_map_inputs(inputs).id;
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
          o.result_json = map_result(*m).dump();
          if (!ctx.store.insert_object(o))
            ctx.store.update_object("map", id, "ready", o.result_json);
          send_json(res, 200, object_json(*ctx.store.find_object("map", id)));
          return;
        }
        json job = {{"inputs", inputs_json(inputs)}};
        if (request.adaptive) job["adaptive"] = adaptive_json(*request.adaptive);
        start_job_object(ctx, res, at, body.dump(), "map_build", job);
      },
      Creates::kYes);
  add_route(http, ctx, Method::kGet, "/v1/maps", "/v1/maps",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              // The shipped maps first (on the first page), then the stored ones; a shipped map
              // that was requested is listed once, stored, marked built-in.
              json builtins = json::array();
              std::vector<std::string> shipped;
              for (const auto& m : api::shipped_maps()) {
                shipped.push_back(m.id);
                if (!ctx.store.find_object("map", m.id))
                  builtins.push_back(builtin_map_json(m, false));
              }
              send_object_page(ctx, req, res, "map", "/v1/maps", builtins, [&](json& item) {
                item["builtin"] = std::find(shipped.begin(), shipped.end(), item.value("id", "")) !=
                                  shipped.end();
              });
            });
  add_route(http, ctx, Method::kGet, "/v1/maps/([0-9a-f]{1,64})", "/v1/maps/{id}",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              if (auto o = ctx.store.find_object("map", id)) {
                auto doc = object_json(*o);
                doc["builtin"] = static_cast<bool>(shipped_map(id));
                send_object_text(req, res, json_text(doc), o->status == "ready");
              } else if (auto m = shipped_map(id)) {
                send_object_text(req, res, json_text(builtin_map_json(*m, true)), true);
              } else {
                not_found("map", id);
              }
            });
  add_route(http, ctx, Method::kDelete, "/v1/maps/([0-9a-f]{1,64})", "/v1/maps/{id}",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              if (shipped_map(id)) {
                Problem p = make_problem(403, "builtin", "Built-in maps cannot be deleted",
                                         "map " + id + " is shipped with the server (data/maps)");
                throw HttpError(p);
              }
              // The fitted file stays in the map cache (the CLI's too): requesting the map
              // again stores it again without a solve.
              delete_stored_object(ctx, res, "map", id, "map");
            });
  add_route(http, ctx, Method::kGet, "/v1/maps/([0-9a-f]{1,64})/download", "/v1/maps/{id}/download",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              if (!built_map(ctx, id)) not_found("built map", id);
              auto m = api::find_map(id);
              if (!m) not_found("map artifact", id);
              std::ifstream in(m->path);
              std::ostringstream s;
              s << in.rdbuf();
              res.set_header("Content-Disposition",
                             "attachment; filename=\"map-" + id.substr(0, 16) + ".json\"");
              // The artifact of a map id never changes.
              send_object_text(req, res, s.str(), true);
            });
  add_route(http, ctx, Method::kPost, "/v1/maps/([0-9a-f]{1,64})/eval", "/v1/maps/{id}/eval",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              auto body = json_body(req);
              if (!built_map(ctx, id)) not_found("built map", id);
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
