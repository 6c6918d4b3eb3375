#pragma once
// One client connection of `pitwall serve` and httplib's view of one request on it. The
// connection manager (server/connection_manager.hpp) reads a request's bytes ahead into the
// connection's buffer without a thread; an HTTP thread then runs httplib's request processing
// over a ConnectionStream, which reads the buffered bytes first and the socket after them, never
// past the request's deadline, and writes the answer within its own deadline.
#include <chrono>
#include <cstddef>
#include <string>

#include <httplib.h>

namespace pitwall::server {

using SteadyClock = std::chrono::steady_clock;

struct Connection {
  int fd = -1;
  std::string peer;          // the client's address: the per-client limit counts by it
  std::string buffer;        // bytes read from the socket and not yet consumed by a request
  std::size_t requests = 0;  // answered on this connection
  bool reading = false;      // a request is under way (its deadline is running)
  SteadyClock::time_point deadline;
};

class ConnectionStream final : public httplib::Stream {
 public:
  ConnectionStream(Connection& connection, SteadyClock::duration answer_time)
      : c_(connection), answer_time_(answer_time) {}
  // The bytes httplib read stay consumed; the rest (a pipelined request) stays buffered.
  ~ConnectionStream() override { c_.buffer.erase(0, consumed_); }
  ConnectionStream(const ConnectionStream&) = delete;
  ConnectionStream& operator=(const ConnectionStream&) = delete;

  bool is_readable() const override;
  bool is_writable() const override;
  ssize_t read(char* ptr, size_t size) override;
  ssize_t write(const char* ptr, size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  socket_t socket() const override { return c_.fd; }

 private:
  SteadyClock::time_point answer_deadline() const;

  Connection& c_;
  SteadyClock::duration answer_time_;
  std::size_t consumed_ = 0;
  mutable SteadyClock::time_point answer_deadline_{};  // set by the answer's first write
};

// Waits until fd is ready for `events` (POLLIN, POLLOUT) or the deadline passes; false then.
bool wait_for(int fd, short events, SteadyClock::time_point deadline);
// The numeric address of a socket's peer (or its own end), "" when the socket has none.
std::string socket_address(int fd, bool peer, int* port = nullptr);

}  // namespace pitwall::server
