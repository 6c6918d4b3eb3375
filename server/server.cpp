#include "server/server.hpp"

#include <httplib.h>
#include <sys/resource.h>
#include <sys/socket.h>

#include <cctype>
#include <chrono>
#include <filesystem>
#include <memory>
#include <thread>

#include "server/context.hpp"
#include "server/http_server.hpp"
#include "server/http_util.hpp"
#include "server/job_runner.hpp"
#include "server/request_limits.hpp"
#include "server/request_policy.hpp"
#include "server/routes.hpp"
// The dashboard: static files served beside the API (GET /, GET /dashboard/<file>).
#include "server/static_files.hpp"

namespace pitwall::server {
namespace {

using nlohmann::json;

// HTTP threads beyond the compute tasks' (see http_threads).
constexpr std::size_t kSpareHttpThreads = 64;
// Descriptors besides the connections: the database, worker pipes, files being served.
constexpr std::size_t kReservedDescriptors = 64;

// A client's X-Request-Id is kept only when it is short and plain, never reflected otherwise.
bool plain_request_id(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  for (const char c : id) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) {
      return false;
    }
  }
  return true;
}

std::string status_slug(int status) {
  switch (status) {
    case 400:
      return "malformed-request";
    case 404:
      return "not-found";
    case 405:
      return "method-not-allowed";
    case 413:
      return "payload-too-large";
    case 414:
      return "uri-too-long";
    case 416:
      return "range-not-satisfiable";
    default:
      return status >= 500 ? "internal-error" : "client-error";
  }
}

// A synchronous request holds its HTTP thread while it waits for a worker, so there must be
// threads for every waiting and running task; the spare ones are for requests that need no
// worker (idle connections hold no thread: server/connection_manager.hpp).
std::size_t http_threads(const ServerConfig& cfg, std::size_t workers) {
  return cfg.http_threads ? cfg.http_threads : workers + cfg.queue_limit + kSpareHttpThreads;
}

// Every open connection is a descriptor: the soft limit (often 1024) is raised to the hard
// one so that the connection limit, not the descriptor limit, is what a client meets.
void raise_descriptor_limit(Context& ctx) {
  rlimit lim{};
  if (::getrlimit(RLIMIT_NOFILE, &lim) != 0) return;
  if (lim.rlim_cur < lim.rlim_max) {
    lim.rlim_cur = lim.rlim_max;
    ::setrlimit(RLIMIT_NOFILE, &lim);
    ::getrlimit(RLIMIT_NOFILE, &lim);
  }
  const auto needed = ctx.config.connections.max_connections + kReservedDescriptors;
  if (lim.rlim_cur < needed) {
    ctx.log({{"level", "warning"},
             {"event", "descriptor_limit"},
             {"message", "the open-file limit is below max_connections + " +
                             std::to_string(kReservedDescriptors)},
             {"limit", static_cast<std::uint64_t>(lim.rlim_cur)}});
  }
}

}  // namespace

Server::Server(const ServerConfig& config) : ctx_(std::make_unique<Context>(config)) {
  Context* ctx = ctx_.get();
  http_ = std::make_unique<HttpServer>(
      config.connections, config.limits, http_threads(config, ctx->compute.workers()),
      [ctx](const std::string& slug) { ctx->metrics.count_rejected(slug); });
  http_->connections().retry_after_s = config.retry_after_s;
}

Server::~Server() {
  stop();
}

int Server::start() {
  Context& ctx = *ctx_;
  auto& http = *http_;
  const auto& cfg = ctx.config;
  raise_descriptor_limit(ctx);
  http.set_payload_max_length(cfg.limits.max_body_bytes);
  // A response is written in pieces (headers, body): with Nagle's algorithm the last piece
  // waits for the ACK of the first, which a keep-alive client delays (~40 ms on Linux).
  http.set_tcp_nodelay(true);

  http.set_pre_routing_handler([&ctx](const httplib::Request& req, httplib::Response& res) {
    auto& st = request_state();
    st.started = std::chrono::steady_clock::now();
    st.route = "unmatched";
    const auto given = req.get_header_value("X-Request-Id");
    st.request_id = plain_request_id(given) ? given : random_id();
    res.set_header("X-Request-Id", st.request_id);
    // httplib 0.11.4 applies a request's byte ranges to whatever is answered, API and error
    // bodies too, and as many as the client lists (a multipart answer each): they are taken
    // off the request and only static files honour one (send_static).
    st.ranges = std::move(const_cast<httplib::Request&>(req).ranges);
    const_cast<httplib::Request&>(req).ranges.clear();
    // Host and Origin first: a request for a host this server does not answer (DNS
    // rebinding) or a write from a foreign page is refused before anything else is looked at.
    std::optional<Problem> problem = check_access(req, res, ctx.access);
    if (!problem) problem = check_request(req, ctx.config);
    if (!problem && !ctx.accepting) {
      problem = make_problem(503, "shutting-down", "The server is shutting down",
                             "retry against another instance or later");
      problem->retry_after_s = ctx.config.retry_after_s;
    }
    if (!problem && req.method == "OPTIONS") {
      // Answered from the route table, never by a route handler (httplib has none for it).
      answer_options(req, res, ctx.access, ctx.routes);
      return httplib::Server::HandlerResponse::Handled;
    }
    if (!problem) {
      // RFC 9112 §6.3: a request with neither Transfer-Encoding nor Content-Length has no
      // body (e.g. `curl -X POST .../cancel`). httplib 0.11.4 would read such a POST's body
      // until the connection closes, so it is told the length: zero. (Transfer-Encoding was
      // refused above.)
      if (!req.has_header("Content-Length")) {
        const_cast<httplib::Request&>(req).set_header("Content-Length", "0");
      }
      return httplib::Server::HandlerResponse::Unhandled;
    }
    st.route = "rejected";
    ctx.metrics.count_rejected(problem->slug);
    send_problem(res, *problem);
    // The body (if any) is never read, so the connection must not carry another request.
    close_after_answer(req, res);
    return httplib::Server::HandlerResponse::Handled;
  });
  http.set_error_handler(httplib::Server::HandlerWithResponse(
      [&ctx](const httplib::Request& req, httplib::Response& res) {
        // Error answers are whole: httplib applies the ranges after this handler, and a Range
        // it could not parse (416 before any routing) may have left some on the request.
        const_cast<httplib::Request&>(req).ranges.clear();
        if (!res.body.empty() || res.content_provider_)
          return httplib::Server::HandlerResponse::Unhandled;
        // httplib answers 404 for a known path asked with another method.
        if (answer_method_not_allowed(req, res, ctx.routes))
          return httplib::Server::HandlerResponse::Handled;
        const auto slug = status_slug(res.status);
        send_problem(
            res, make_problem(res.status, slug, slug, res.status == 404 ? "no such endpoint" : ""));
        return httplib::Server::HandlerResponse::Handled;
      }));
  http.set_logger([&ctx](const httplib::Request& req, const httplib::Response& res) {
    auto& st = request_state();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - st.started).count();
    ctx.metrics.record_request(st.route, res.status, seconds);
    // Only our own values: the route pattern, never the raw path or header values.
    ctx.log({{"level", "info"},
             {"event", "request"},
             {"request_id", st.request_id},
             {"method", req.method},
             {"route", st.route},
             {"status", res.status},
             {"duration_s", seconds}});
  });

  register_ops_routes(http, ctx);
  register_catalog_routes(http, ctx);
  register_lap_routes(http, ctx);
  register_map_routes(http, ctx);
  register_race_routes(http, ctx);
  register_mpc_routes(http, ctx);
  register_batch_routes(http, ctx);
  register_job_routes(http, ctx);
  register_car_fit_routes(http, ctx);
  register_race_direct_routes(http, ctx);
  // $PITWALL_DASHBOARD_DIR, the installed copy (the docker image's) or the source tree's.
  mount_dashboard(http, default_dashboard_dir(), &ctx.routes);

  // Debian's compiled httplib 0.11.4 listens with a backlog of 5: in a burst of new
  // connections the rest are dropped and their clients retry after 0.2-1 s (p99 350 ms for 32
  // clients opening a connection per request). Its listening socket is noted as it is made
  // (keeping httplib's default options) and told to listen again with the system's maximum.
  auto listen_fd = std::make_shared<int>(-1);
  http.set_socket_options([listen_fd](socket_t sock) {
    httplib::default_socket_options(sock);
    *listen_fd = sock;
  });
  ctx.jobs->start();
  http.start_connections();
  if (cfg.port == 0) {
    port_ = http.bind_to_any_port(cfg.host);
  } else {
    port_ = http.bind_to_port(cfg.host, cfg.port) ? cfg.port : -1;
  }
  if (port_ < 0) {
    throw std::runtime_error("cannot listen on " + cfg.host + ":" + std::to_string(cfg.port));
  }
  if (*listen_fd < 0 || ::listen(*listen_fd, SOMAXCONN) != 0) {
    ctx.log({{"level", "warning"},
             {"event", "listen_backlog"},
             {"message", "the listen backlog stays httplib's 5"}});
  }
  http.set_socket_options(httplib::default_socket_options);
  ctx.log({{"level", "info"},
           {"event", "listening"},
           {"host", cfg.host},
           {"port", port_},
           {"database", cfg.db_path},
           {"workers", ctx.compute.workers()},
           {"queue_limit", cfg.queue_limit}});
  return port_;
}

void Server::run() {
  {
    const std::lock_guard lock(run_mutex_);
    if (stop_requested_) return;
    run_entered_ = true;
  }
  http_->listen_after_bind();
  run_returned_ = true;
}

void Server::stop() {
  bool entered = false;
  {
    const std::lock_guard lock(run_mutex_);
    stop_requested_ = true;
    entered = run_entered_;
  }
  if (!ctx_ || !ctx_->accepting.exchange(false)) return;
  ctx_->log({{"level", "info"}, {"event", "shutting_down"}});
  // run() is on its way into the listen loop: wait until httplib says it runs (or it has
  // already returned), so that its stop() closes the socket the loop accepts on.
  while (entered && !run_returned_ && !http_->is_running())
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  http_->stop();
  ctx_->jobs->stop();
  ctx_->compute.shutdown();
  http_->stop_connections();
}

}  // namespace pitwall::server
