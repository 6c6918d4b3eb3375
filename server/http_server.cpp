#include "server/http_server.hpp"

namespace pitwall::server {
namespace {

// httplib's accept loop runs every accepted socket through its task queue: admitting one to
// the connection manager does not block, so it runs right there on the accept thread.
class RunAtOnce final : public httplib::TaskQueue {
 public:
  void enqueue(std::function<void()> fn) override { fn(); }
  void shutdown() override {}
};

}  // namespace

HttpServer::HttpServer(const ConnectionLimits& limits, const RequestLimits& request_limits,
                       std::size_t threads, ConnectionManager::Refused refused)
    : answer_time_(std::chrono::duration_cast<SteadyClock::duration>(
          std::chrono::duration<double>(limits.answer_deadline_s))),
      connections_(
          limits, request_limits, threads,
          [this](Connection& c, bool last) { return serve_one(c, last); }, std::move(refused)) {
  new_task_queue = [] { return new RunAtOnce; };
}

HttpServer::~HttpServer() {
  connections_.stop();
}

bool HttpServer::process_and_close_socket(socket_t sock) {
  connections_.admit(sock);
  return true;
}

bool HttpServer::serve_one(Connection& c, bool last) {
  ConnectionStream stream(c, answer_time_);
  bool closed = false;
  const bool answered = process_request(stream, last, closed, nullptr);
  return answered && !closed;
}

}  // namespace pitwall::server
