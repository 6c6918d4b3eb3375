#pragma once
// The connections of `pitwall serve`, before and between httplib's request processing.
// cpp-httplib 0.11.4 gives each connection a pool thread from accept to close and times out
// each read, not a request: a client sending a header line every few seconds holds a thread
// indefinitely, and a hundred of them leave none for anyone else. Here the accept loop only
// admits a socket (total and per-client-address limits, answered 503/429 at once); one epoll
// thread reads every request's headers and body into its connection's buffer under a deadline
// for the whole request (408 when it passes) and idle keep-alive connections wait there too;
// only a complete request (or one whose body the thread must read: no length, Expect, over the
// read-ahead budget) is handed to an HTTP thread, for exactly one request, after which the
// connection comes back. Slow clients thus cost a socket and a buffer, never a thread.
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <vector>

#include "server/config.hpp"
#include "server/connection.hpp"

namespace httplib {
class ThreadPool;
}

namespace pitwall::server {

// How far a request's bytes go, judged on what has arrived (httplib parses it for real).
enum class RequestProgress {
  kIncomplete,    // headers or body still arriving
  kComplete,      // headers and Content-Length body all here
  kThreadReads,   // headers here; the body is for httplib's thread to read or refuse
  kHeadersTooBig  // no end of headers within the header limit: 431
};
RequestProgress scan_request(std::string_view bytes, const RequestLimits& limits);

class ConnectionManager {
 public:
  // Answers the request at the front of the connection's buffer; true keeps the connection
  // for another request. `last`: the answer must close it.
  using Serve = std::function<bool(Connection&, bool last)>;
  // A connection refused or ended by a limit, by problem slug (metrics).
  using Refused = std::function<void(const std::string& slug)>;

  ConnectionManager(ConnectionLimits limits, RequestLimits request_limits, std::size_t threads,
                    Serve serve, Refused refused);
  ~ConnectionManager();
  ConnectionManager(const ConnectionManager&) = delete;
  ConnectionManager& operator=(const ConnectionManager&) = delete;

  void start();
  // An accepted socket, from httplib's accept loop: never blocks, always takes the socket.
  void admit(int fd);
  // Closes idle and half-read connections, lets the requests being answered finish (their
  // answers close their connections) and joins the threads.
  void stop();
  std::size_t open_connections() const;
  int retry_after_s = 5;  // on 503 too-many-connections

 private:
  void loop();
  void take_handed_back(std::vector<std::pair<Connection*, bool>>& batch);
  void read_from(Connection& c);
  void judge(Connection& c, bool eof);
  void dispatch(Connection& c);
  enum class FollowUp { kReady, kNotYet, kClosed };
  // On an HTTP thread, after an answer: is the connection's next request here (or soon)?
  FollowUp follow_up(Connection& c);
  void answer_and_close(Connection& c, int status, const std::string& slug,
                        const std::string& title, const std::string& detail);
  void close(Connection& c);   // any thread; the connection must be out of the epoll set
  void unwait(Connection& c);  // loop thread: out of the epoll set and the read-ahead budget
  void wake();

  const ConnectionLimits limits_;
  const RequestLimits request_limits_;
  Serve serve_;
  Refused refused_;
  std::unique_ptr<httplib::ThreadPool> pool_;
  std::size_t threads_;
  int epoll_fd_ = -1;
  int wake_fd_ = -1;
  std::thread loop_thread_;

  mutable std::mutex mutex_;
  bool stopping_ = false;                                      // guarded by mutex_
  std::unordered_map<int, std::unique_ptr<Connection>> open_;  // guarded by mutex_
  std::unordered_map<std::string, std::size_t> per_client_;    // guarded by mutex_
  std::vector<std::pair<Connection*, bool>> handed_back_;      // (conn, new): mutex_
  // Only the loop thread touches these.
  std::unordered_map<int, Connection*> waiting_;
  std::size_t buffered_bytes_ = 0;
};

}  // namespace pitwall::server
