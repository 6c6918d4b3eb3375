// Operations endpoints, outside /v1: liveness, readiness, Prometheus metrics, the OpenAPI
// document.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "api/data_dir.hpp"
#include "api/version.hpp"
#include "server/http_util.hpp"
#include "server/references.hpp"
#include "server/routes.hpp"

namespace pitwall::server {
namespace {

using nlohmann::json;

std::string openapi_text(const Context& ctx) {
  std::vector<std::filesystem::path> candidates;
  if (!ctx.config.openapi_path.empty()) candidates.push_back(ctx.config.openapi_path);
  candidates.push_back(api::data_dir().parent_path() / "openapi.yaml");
  candidates.push_back(api::resource_dir() / "openapi.yaml");
  for (const auto& p : candidates) {
    std::ifstream in(p);
    if (in) {
      std::ostringstream s;
      s << in.rdbuf();
      return s.str();
    }
  }
  return {};
}

}  // namespace

void register_ops_routes(httplib::Server& http, Context& ctx) {
  add_route(http, ctx, Method::kGet, "/healthz", "/healthz",
            [](const httplib::Request&, httplib::Response& res) {
              send_json(res, 200, {{"status", "ok"}, {"version", api::kVersion}});
            });
  add_route(http, ctx, Method::kGet, "/readyz", "/readyz",
            [&ctx](const httplib::Request&, httplib::Response& res) {
              const bool db = ctx.store.schema_version() > 0;
              // A server that cannot store answers every write 503: not ready. Cheap: a
              // write transaction begun and rolled back (waiting at most 1 s for another
              // process's lock), and one small file made and removed.
              const bool db_writable = db && ctx.store.accepts_writes(std::min(
                                                 ctx.config.storage_busy_timeout_ms, 1000));
              const bool files_writable = files_dir_writable(ctx);
              const bool workers = ctx.compute.workers() > 0;
              const bool room = ctx.compute.accepting();
              json failed = json::array();
              for (const auto& [name, ok] : {std::pair<const char*, bool>{"database", db},
                                             {"database_writable", db_writable},
                                             {"files_writable", files_writable},
                                             {"workers", workers},
                                             {"queue", room},
                                             {"accepting", ctx.accepting.load()}}) {
                if (!ok) failed.push_back(name);
              }
              const bool ready = failed.empty();
              if (!ready) res.set_header("Retry-After", std::to_string(ctx.config.retry_after_s));
              send_json(res, ready ? 200 : 503,
                        {{"status", ready ? "ready" : "not_ready"},
                         {"failed", failed},
                         {"database", db},
                         {"database_writable", db_writable},
                         {"files_writable", files_writable},
                         {"workers", ctx.compute.workers()},
                         {"queue_depth", ctx.compute.depth()},
                         {"queue_running", ctx.compute.running()},
                         {"queue_capacity", ctx.compute.capacity()},
                         {"accepting", ctx.accepting.load()}});
            });
  add_route(http, ctx, Method::kGet, "/metrics", "/metrics",
            [&ctx](const httplib::Request&, httplib::Response& res) {
              res.set_content(ctx.metrics.render(ctx.gauges()),
                              "text/plain; version=0.0.4; charset=utf-8");
            });
  add_route(http, ctx, Method::kGet, "/openapi.yaml", "/openapi.yaml",
            [&ctx](const httplib::Request&, httplib::Response& res) {
              const auto text = openapi_text(ctx);
              if (text.empty())
                fail(404, "not-found", "Not found", "openapi.yaml is not installed");
              send_static(res, text, "application/yaml");
            });
}

}  // namespace pitwall::server
