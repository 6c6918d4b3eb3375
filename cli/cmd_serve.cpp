// pitwall serve: the HTTP service (server/, docs/service.md). Flags override the environment
// (PITWALL_HOST, PITWALL_PORT, PITWALL_DB, PITWALL_WORKERS, PITWALL_QUEUE_LIMIT,
// PITWALL_TIME_LIMIT_S, PITWALL_TOKEN, PITWALL_ALLOWED_HOSTS, PITWALL_CORS_ORIGINS,
// PITWALL_MAX_STORED_FILE_BYTES). SIGTERM and SIGINT shut it down gracefully.
#include <malloc.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "cli/command.hpp"
#include "cli/self_exe.hpp"
#include "engine/model/error.hpp"
#include "server/server.hpp"

namespace pitwall::cli {
namespace {

int g_signal_pipe[2] = {-1, -1};

void on_signal(int) {
  const char c = 1;
  // Async-signal-safe: the main thread reads the pipe and stops the server.
  [[maybe_unused]] const auto n = ::write(g_signal_pipe[1], &c, 1);
}

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::string(v) : fallback;
}

double whole_in(const Args& args, const std::string& flag, const char* env, double fallback,
                double lo, double hi) {
  double v = fallback;
  if (const char* e = std::getenv(env); e != nullptr && *e != '\0') {
    char* end = nullptr;
    v = std::strtod(e, &end);
    if (end == e || *end != '\0') throw engine::InputError(env, "must be a number", "");
  }
  if (const auto f = args.number(flag)) v = *f;
  if (!(v >= lo && v <= hi) || std::floor(v) != v) {
    throw engine::InputError(
        "--" + flag, "is out of range",
        std::to_string(static_cast<long>(lo)) + ".." + std::to_string(static_cast<long>(hi)));
  }
  return v;
}

// A list flag: every --flag given, each also split at commas; the environment's list when the
// flag is not given (as for the other flags, the flag wins).
std::vector<std::string> list_flag(const Args& args, const std::string& flag, const char* env) {
  std::vector<std::string> given = args.all(flag);
  if (given.empty()) {
    if (const char* e = std::getenv(env); e != nullptr && *e != '\0') given.emplace_back(e);
  }
  std::vector<std::string> out;
  for (const auto& value : given) {
    std::size_t start = 0;
    while (start <= value.size()) {
      const auto comma = std::min(value.find(',', start), value.size());
      auto item = value.substr(start, comma - start);
      item.erase(0, item.find_first_not_of(" \t"));
      item.erase(item.find_last_not_of(" \t") + 1);
      if (!item.empty()) out.push_back(item);
      start = comma + 1;
    }
  }
  return out;
}

int run_serve(const Args& args, std::ostream&) {
  // glibc gives threads up to 8 malloc arenas per core, each keeping what it freed: under
  // repeated hostile traffic two arenas held the server's memory at 75 MB where the default
  // settled at 120 MB (docs/service.md, Hostile-client suite). $MALLOC_ARENA_MAX still wins.
  if (std::getenv("MALLOC_ARENA_MAX") == nullptr) ::mallopt(M_ARENA_MAX, 2);
  server::ServerConfig c;
  c.host = args.get_or("host", env_or("PITWALL_HOST", c.host));
  c.port = static_cast<int>(whole_in(args, "port", "PITWALL_PORT", 8080, 0, 65535));
  c.db_path = args.get_or("db", env_or("PITWALL_DB", c.db_path));
  c.workers = static_cast<std::size_t>(whole_in(args, "workers", "PITWALL_WORKERS", 0, 0, 256));
  c.queue_limit =
      static_cast<std::size_t>(whole_in(args, "queue-limit", "PITWALL_QUEUE_LIMIT", 16, 1, 10000));
  c.sync_time_limit_s = whole_in(args, "time-limit-s", "PITWALL_TIME_LIMIT_S", 120, 1, 3600);
  c.connections.max_connections = static_cast<std::size_t>(
      whole_in(args, "max-connections", "PITWALL_MAX_CONNECTIONS", 1024, 1, 100000));
  c.connections.max_connections_per_client = static_cast<std::size_t>(
      whole_in(args, "max-client-connections", "PITWALL_MAX_CLIENT_CONNECTIONS", 128, 1, 100000));
  c.connections.request_deadline_s =
      whole_in(args, "request-timeout-s", "PITWALL_REQUEST_TIMEOUT_S", 10, 1, 600);
  c.token = args.get_or("token", env_or("PITWALL_TOKEN", ""));
  c.allowed_hosts = list_flag(args, "allowed-host", "PITWALL_ALLOWED_HOSTS");
  c.cors_origins = list_flag(args, "cors-origin", "PITWALL_CORS_ORIGINS");
  c.limits.max_stored_file_bytes = static_cast<std::size_t>(
      whole_in(args, "max-stored-file-bytes", "PITWALL_MAX_STORED_FILE_BYTES",
               static_cast<double>(c.limits.max_stored_file_bytes), 1024, 64u << 20));
  c.openapi_path = args.get_or("openapi", "");
  c.worker_argv = {self_exe(), "worker"};
  c.log = args.has("quiet") ? nullptr : &std::cerr;

  if (::pipe(g_signal_pipe) != 0) throw std::runtime_error("pipe failed");
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGTERM, &sa, nullptr);
  ::sigaction(SIGINT, &sa, nullptr);

  server::Server srv(c);
  const int port = srv.start();
  std::cout << "pitwall serve: listening on http://" << c.host << ":" << port << "\n" << std::flush;
  std::thread waiter([&] {
    char ch;
    while (::read(g_signal_pipe[0], &ch, 1) < 0 && errno == EINTR) {
    }
    srv.stop();
  });
  srv.run();
  // run() returns after stop(); wake the waiter if the server stopped by itself.
  on_signal(0);
  waiter.join();
  return 0;
}

}  // namespace

std::vector<Command> serve_commands() {
  CommandSpec spec{
      "serve",
      "run the HTTP service (REST/JSON API, durable jobs; docs/service.md)",
      "pitwall serve [--port 8080] [--host 127.0.0.1] [--db pitwall.db] [--workers N] "
      "[--queue-limit N] [--allowed-host NAME]... [--cors-origin ORIGIN]...",
      {{"port", "N", "TCP port; 0 picks a free one ($PITWALL_PORT)", "8080"},
       {"host", "ADDR", "bind address ($PITWALL_HOST)", "127.0.0.1"},
       {"db", "FILE", "SQLite database ($PITWALL_DB); files beside it in FILE.files/",
        "pitwall.db"},
       {"workers", "N", "solver worker processes ($PITWALL_WORKERS)",
        "one per CPU the process may use"},
       {"queue-limit", "N", "compute tasks that may wait before 503 ($PITWALL_QUEUE_LIMIT)", "16"},
       {"time-limit-s", "S", "time limit of plans, sweeps, MPC steps ($PITWALL_TIME_LIMIT_S)",
        "120"},
       {"max-connections", "N", "connections open at once; 503 beyond ($PITWALL_MAX_CONNECTIONS)",
        "1024"},
       {"max-client-connections", "N",
        "connections from one client address; 429 beyond ($PITWALL_MAX_CLIENT_CONNECTIONS)", "128"},
       {"request-timeout-s", "S",
        "a request's headers and body must arrive within S; 408 beyond "
        "($PITWALL_REQUEST_TIMEOUT_S)",
        "10"},
       {"token", "T", "bearer token required for every write ($PITWALL_TOKEN)", "none"},
       {"allowed-host", "NAME",
        "a Host header name to answer besides localhost, 127.0.0.1, [::1] and --host; "
        "repeatable or comma-separated, * for any ($PITWALL_ALLOWED_HOSTS)",
        "those only; any on 0.0.0.0 or ::"},
       {"cors-origin", "ORIGIN",
        "an origin (scheme://host[:port]) whose pages may call the API; repeatable or "
        "comma-separated ($PITWALL_CORS_ORIGINS)",
        "none"},
       {"max-stored-file-bytes", "N",
        "largest track, car, regulations or grid file a POST may store; 413 above "
        "($PITWALL_MAX_STORED_FILE_BYTES)",
        "2097152"},
       {"openapi", "FILE", "the openapi.yaml served at /openapi.yaml", "the repository's"},
       {"quiet", "", "no JSON log lines on stderr", ""}},
      0};
  return {Command{spec, run_serve}};
}

}  // namespace pitwall::cli
