#pragma once
// The Pitwall HTTP service: cpp-httplib's server with the request limits, routes,
// logging and metrics of server/, over one database, a bounded compute queue of solver worker
// processes and the durable job runner. `pitwall serve` (cli/cmd_serve.cpp) and the tests
// start it; docs/service.md describes it.
#include <atomic>
#include <memory>
#include <mutex>

#include "server/config.hpp"

namespace pitwall::server {

struct Context;
class HttpServer;

class Server {
 public:
  explicit Server(const ServerConfig& config);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Opens the database, starts the workers and the job runner (re-queueing unfinished jobs)
  // and binds; returns the port (config.port 0: an ephemeral one). Throws when it cannot bind.
  int start();
  // Serves until stop(); call after start(). Returns at once if stop() came first.
  void run();
  // Graceful: stop accepting, stop and checkpoint running jobs, stop the workers, close. Safe
  // from any thread at any time, also before or while run() enters httplib's listen loop.
  void stop();
  int port() const { return port_; }
  Context& context() { return *ctx_; }

 private:
  std::unique_ptr<Context> ctx_;
  std::unique_ptr<HttpServer> http_;
  int port_ = -1;
  // httplib 0.11.4's stop() acts only once its listen loop has set is_running(): a stop()
  // between run() being called and that point is lost and the loop blocks in accept()
  // for good (a SIGTERM right after start, or a test that made no request).
  std::mutex run_mutex_;
  bool stop_requested_ = false;  // guarded by run_mutex_
  bool run_entered_ = false;     // guarded by run_mutex_
  std::atomic<bool> run_returned_{false};
};

}  // namespace pitwall::server
