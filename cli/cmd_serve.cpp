// pitwall serve: the HTTP service (server/, docs/service.md). Flags override the environment
// (PITWALL_HOST, PITWALL_PORT, PITWALL_DB, PITWALL_WORKERS, PITWALL_QUEUE_LIMIT,
// PITWALL_TIME_LIMIT_S, PITWALL_TOKEN). SIGTERM and SIGINT shut it down gracefully.
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <thread>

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

int run_serve(const Args& args, std::ostream&) {
  server::ServerConfig c;
  c.host = args.get_or("host", env_or("PITWALL_HOST", c.host));
  c.port = static_cast<int>(whole_in(args, "port", "PITWALL_PORT", 8080, 0, 65535));
  c.db_path = args.get_or("db", env_or("PITWALL_DB", c.db_path));
  c.workers = static_cast<std::size_t>(whole_in(args, "workers", "PITWALL_WORKERS", 0, 0, 256));
  c.queue_limit =
      static_cast<std::size_t>(whole_in(args, "queue-limit", "PITWALL_QUEUE_LIMIT", 16, 1, 10000));
  c.sync_time_limit_s = whole_in(args, "time-limit-s", "PITWALL_TIME_LIMIT_S", 120, 1, 3600);
  c.token = args.get_or("token", env_or("PITWALL_TOKEN", ""));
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
      "[--queue-limit N]",
      {{"port", "N", "TCP port; 0 picks a free one ($PITWALL_PORT)", "8080"},
       {"host", "ADDR", "bind address ($PITWALL_HOST)", "127.0.0.1"},
       {"db", "FILE", "SQLite database ($PITWALL_DB); files beside it in FILE.files/",
        "pitwall.db"},
       {"workers", "N", "solver worker processes ($PITWALL_WORKERS)", "one per core"},
       {"queue-limit", "N", "compute tasks that may wait before 503 ($PITWALL_QUEUE_LIMIT)", "16"},
       {"time-limit-s", "S", "time limit of plans, sweeps, MPC steps ($PITWALL_TIME_LIMIT_S)",
        "120"},
       {"token", "T", "bearer token required for every write ($PITWALL_TOKEN)", "none"},
       {"openapi", "FILE", "the openapi.yaml served at /openapi.yaml", "the repository's"},
       {"quiet", "", "no JSON log lines on stderr", ""}},
      0};
  return {Command{spec, run_serve}};
}

}  // namespace pitwall::cli
