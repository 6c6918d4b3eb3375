// Race plans and fuel-load sweeps: POST computes synchronously in a solver worker (or, for a
// plan with "post_evaluate": true, starts a post_evaluation job); equal requests answer the
// stored object without a solve.
#include "api/race_use_cases.hpp"
#include "server/http_util.hpp"
#include "server/job_objects.hpp"
#include "server/job_runner.hpp"
#include "server/objects.hpp"
#include "server/references.hpp"
#include "server/routes.hpp"
#include "server/sync_compute.hpp"

namespace pitwall::server {
namespace {

using nlohmann::json;

// The envelope of a stored object as the uncached path makes it; kept in memory when the object
// is finished and keyed by its inputs (its id is its inputs hash), so POST and GET find it.
std::string object_text(Context& ctx, const storage::ObjectRecord& o, std::uint64_t ticket) {
  auto text = json_text(object_json(o));
  if (o.status == "ready" && o.id == o.inputs_hash) ctx.responses.put(o.kind, o.id, text, ticket);
  return text;
}

// Answers from memory when the object's answer is kept there; true if it was.
bool send_cached(Context& ctx, httplib::Response& res, const std::string& kind,
                 const std::string& id) {
  const auto body = ctx.responses.find(kind, id);
  if (!body) return false;
  res.set_header("X-Pitwall-Cache", "hit");
  send_json_text(res, 200, *body);
  return true;
}

// The same for GET, with its ETag (kept answers are of ready objects: immutable).
bool send_cached_get(Context& ctx, const httplib::Request& req, httplib::Response& res,
                     const std::string& kind, const std::string& id) {
  const auto body = ctx.responses.find(kind, id);
  if (!body) return false;
  res.set_header("X-Pitwall-Cache", "hit");
  send_object_text(req, res, *body, true);
  return true;
}

void register_kind(httplib::Server& http, Context& ctx, const std::string& kind,
                   const std::string& plural) {
  const std::string base = "/v1/" + plural;
  add_route(
      http, ctx, Method::kPost, base, base,
      [&ctx, kind, base](const httplib::Request& req, httplib::Response& res) {
        const auto body = json_body(req);
        auto resolved = body;
        resolve_references(ctx, resolved);
        bool post_evaluate = false;
        if (kind == "plan") {
          post_evaluate =
              api::plan_request_from_json(resolved, "request body").post_evaluation.enabled;
        } else {
          api::sweep_request_from_json(resolved, "request body");
        }
        const auto hash = inputs_hash_of(kind, body);
        const auto url = base + "/" + hash;
        if (send_cached(ctx, res, kind, hash)) return;
        res.set_header("X-Pitwall-Cache", "miss");
        const auto ticket = ctx.responses.ticket();
        const JobObjectAddress at{kind, hash, kind + "_id", url};
        if (answer_stored_object(ctx, res, ctx.store.find_object_by_hash(kind, hash), at,
                                 [&](const storage::ObjectRecord& o) {
                                   send_json_text(res, 200, object_text(ctx, o, ticket));
                                 }))
          return;
        if (post_evaluate) {
          start_job_object(ctx, res, at, body.dump(), "post_evaluation", json{{"body", resolved}});
          return;
        }
        UseCaseCall call;
        call.use_case = kind;
        call.body = resolved;
        call.time_limit_s = ctx.config.sync_time_limit_s;
        const auto doc = run_use_case(ctx, call);
        require_solved(kind, doc);
        storage::ObjectRecord o;
        o.id = hash;
        o.kind = kind;
        o.inputs_hash = hash;
        o.request_json = body.dump();
        o.result_json = doc.dump();
        bool created = ctx.store.insert_object(o);
        if (!created && ctx.store.find_object(kind, hash)->status == "failed") {
          ctx.store.update_object(kind, hash, "ready", o.result_json);
          created = true;
        }
        if (created) res.set_header("Location", url);
        const auto filled = ctx.responses.ticket();
        send_json_text(res, created ? 201 : 200,
                       object_text(ctx, *ctx.store.find_object(kind, hash), filled));
      },
      Creates::kYes);
  add_route(http, ctx, Method::kGet, base + "/([0-9a-f]{1,64})", base + "/{id}",
            [&ctx, kind](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              if (send_cached_get(ctx, req, res, kind, id)) return;
              res.set_header("X-Pitwall-Cache", "miss");
              const auto ticket = ctx.responses.ticket();
              auto o = ctx.store.find_object(kind, id);
              if (!o) not_found(kind, id);
              send_object_text(req, res, object_text(ctx, *o, ticket), o->status == "ready");
            });
  add_route(http, ctx, Method::kDelete, base + "/([0-9a-f]{1,64})", base + "/{id}",
            [&ctx, kind](const httplib::Request& req, httplib::Response& res) {
              delete_stored_object(ctx, res, kind, req.matches[1], kind);
            });
  add_route(http, ctx, Method::kGet, base, base,
            [&ctx, kind, base](const httplib::Request& req, httplib::Response& res) {
              send_object_page(ctx, req, res, kind, base);
            });
}

}  // namespace

void register_race_routes(httplib::Server& http, Context& ctx) {
  register_kind(http, ctx, "plan", "plans");
  register_kind(http, ctx, "sweep", "sweeps");
}

}  // namespace pitwall::server
