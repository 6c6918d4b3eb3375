#pragma once
// cpp-httplib's server with Pitwall's connection handling (server/connection_manager.hpp):
// httplib's accept loop hands each socket to the connection manager instead of pinning it to
// a pool thread, and httplib's request processing (parsing, the request checks, routing,
// writing the answer) runs once per request the manager has read.
#include <cstddef>
#include <functional>
#include <string>

#include <httplib.h>

#include "server/config.hpp"
#include "server/connection_manager.hpp"

namespace pitwall::server {

class HttpServer final : public httplib::Server {
 public:
  HttpServer(const ConnectionLimits& limits, const RequestLimits& request_limits,
             std::size_t threads, ConnectionManager::Refused refused);
  ~HttpServer() override;
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  void start_connections() { connections_.start(); }
  void stop_connections() { connections_.stop(); }
  ConnectionManager& connections() { return connections_; }

 private:
  bool process_and_close_socket(socket_t sock) override;
  bool serve_one(Connection& c, bool last);

  SteadyClock::duration answer_time_;
  ConnectionManager connections_;
};

}  // namespace pitwall::server
