#pragma once
// The Pitwall HTTP service (issue 6): cpp-httplib's server with the request limits, routes,
// logging and metrics of server/, over one database, a bounded compute queue of solver worker
// processes and the durable job runner. `pitwall serve` (cli/cmd_serve.cpp) and the tests
// start it; docs/service.md describes it.
#include <memory>

#include "server/config.hpp"

namespace httplib {
class Server;
}

namespace pitwall::server {

struct Context;

class Server {
 public:
  explicit Server(const ServerConfig& config);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Opens the database, starts the workers and the job runner (re-queueing unfinished jobs)
  // and binds; returns the port (config.port 0: an ephemeral one). Throws when it cannot bind.
  int start();
  void run();  // serves until stop(); call after start()
  // Graceful: stop accepting, stop and checkpoint running jobs, stop the workers, close.
  void stop();
  int port() const { return port_; }
  Context& context() { return *ctx_; }

 private:
  std::unique_ptr<Context> ctx_;
  std::unique_ptr<httplib::Server> http_;
  int port_ = -1;
};

}  // namespace pitwall::server
