// POST /v1/laps: one lap solve, synchronous with a time limit, in a solver worker. The stored
// lap keeps every node; responses downsample the trajectories to `samples` nodes.
#include "api/lap_use_case.hpp"
#include "api/service_requests.hpp"
#include "server/http_util.hpp"
#include "server/objects.hpp"
#include "server/references.hpp"
#include "server/routes.hpp"
#include "server/sync_compute.hpp"

namespace pitwall::server {
namespace {

using nlohmann::json;

constexpr std::int64_t kSamplesDefault = 200;
constexpr std::int64_t kSamplesMax = 100000;

[[noreturn]] void bad_field(const std::string& pointer, const std::string& message,
                            const std::string& limit) {
  Problem p = make_problem(400, "invalid-field", "The request has invalid fields",
                           pointer + ": " + message);
  p.errors = json::array(
      {{{"path", pointer}, {"field", pointer}, {"message", message}, {"limit", limit}}});
  throw HttpError(p);
}

json lap_view(const storage::ObjectRecord& o, std::size_t samples) {
  auto doc = object_json(o);
  auto& r = doc["result"];
  if (r.is_object() && r.contains("trajectory")) {
    r["trajectory"] = api::downsample_trajectory(r["trajectory"], samples);
  }
  if (r.is_object() && r.contains("compare") && r["compare"].is_object() &&
      r["compare"].contains("trajectory")) {
    r["compare"]["trajectory"] = api::downsample_trajectory(r["compare"]["trajectory"], samples);
  }
  doc["samples"] = samples;
  return doc;
}

}  // namespace

void register_lap_routes(httplib::Server& http, Context& ctx) {
  add_route(
      http, ctx, Method::kPost, "/v1/laps", "/v1/laps",
      [&ctx](const httplib::Request& req, httplib::Response& res) {
        auto body = json_body(req);
        std::int64_t samples = kSamplesDefault;
        if (body.contains("samples")) {
          const auto& s = body["samples"];
          if (!s.is_number_integer() || s.get<std::int64_t>() < 0 ||
              s.get<std::int64_t>() > kSamplesMax) {
            bad_field("/samples", "must be a whole number of nodes",
                      "0 <= samples <= " + std::to_string(kSamplesMax));
          }
          samples = s.get<std::int64_t>();
          body.erase("samples");
        }
        // The time limit is the NLP solver's: the QSS lap (a forward-backward
        // integration) is instant and takes none, so the default applies to the NLP
        // only, and a limit given with "method": "qss" is refused as the CLI refuses it.
        const bool qss = body.contains("method") && body["method"] == "qss";
        const double max_s = ctx.config.lap_time_limit_max_s;
        if (!qss && (!body.contains("time_limit_s") || body["time_limit_s"].is_null())) {
          body["time_limit_s"] = ctx.config.lap_time_limit_default_s;
        }
        double time_limit_s = ctx.config.lap_time_limit_default_s;
        if (body.contains("time_limit_s") && !qss) {
          const auto& tl = body["time_limit_s"];
          if (!tl.is_number() || !(tl.get<double>() > 0.0 && tl.get<double>() <= max_s)) {
            char limit[64];
            std::snprintf(limit, sizeof limit, "0 < time_limit_s <= %g", max_s);
            bad_field("/time_limit_s", "is out of range", limit);
          }
          time_limit_s = tl.get<double>();
        }
        auto resolved = body;
        resolve_references(ctx, resolved);
        // Validated here, so that bad input never takes a worker.
        const auto request = api::lap_request_from_json(resolved, "request body");
        const auto hash = inputs_hash_of("lap", body);
        if (auto o = ctx.store.find_object_by_hash("lap", hash)) {
          send_json(res, 200, lap_view(*o, static_cast<std::size_t>(samples)));
          return;
        }
        UseCaseCall call;
        call.use_case = "lap";
        call.body = resolved;
        // The solver's own limit is per solve; a compare lap is a second solve. The rest
        // is process start and setup.
        call.time_limit_s = time_limit_s * (request.compare ? 2.0 : 1.0) + 10.0;
        const auto doc = run_use_case(ctx, call);
        require_solved("lap", doc);
        storage::ObjectRecord o;
        o.id = hash;
        o.kind = "lap";
        o.inputs_hash = hash;
        o.request_json = body.dump();
        o.result_json = doc.dump();
        const bool created = ctx.store.insert_object(o);
        if (created) res.set_header("Location", "/v1/laps/" + hash);
        send_json(res, created ? 201 : 200,
                  lap_view(*ctx.store.find_object("lap", hash), static_cast<std::size_t>(samples)));
      },
      Creates::kYes);
  add_route(http, ctx, Method::kGet, "/v1/laps/([0-9a-f]{1,64})", "/v1/laps/{id}",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              const auto samples = query_int(req, "samples", kSamplesDefault, 0, kSamplesMax);
              auto o = ctx.store.find_object("lap", id);
              if (!o) not_found("lap", id);
              send_object_text(req, res, json_text(lap_view(*o, static_cast<std::size_t>(samples))),
                               o->status == "ready");
            });
  add_route(http, ctx, Method::kDelete, "/v1/laps/([0-9a-f]{1,64})", "/v1/laps/{id}",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              delete_stored_object(ctx, res, "lap", req.matches[1], "lap");
            });
  add_route(http, ctx, Method::kGet, "/v1/laps", "/v1/laps",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              send_object_page(ctx, req, res, "lap", "/v1/laps");
            });
}

}  // namespace pitwall::server
