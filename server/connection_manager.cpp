#include "server/connection_manager.hpp"

#include <httplib.h>
#include <poll.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <optional>
#include <stdexcept>

#include "server/problem.hpp"

namespace pitwall::server {
namespace {

bool same_name(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != b[i]) return false;
  }
  return true;
}

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

const char* reason_phrase(int status) {
  switch (status) {
    case 408:
      return "Request Timeout";
    case 429:
      return "Too Many Requests";
    case 431:
      return "Request Header Fields Too Large";
    default:
      return "Service Unavailable";
  }
}

// A whole answer for a connection httplib never sees: the problem document, then the end.
std::string raw_answer(const Problem& p) {
  const std::string body = p.to_json().dump();
  std::string text = "HTTP/1.1 " + std::to_string(p.status) + " " + reason_phrase(p.status) +
                     "\r\nContent-Type: application/problem+json\r\nContent-Length: " +
                     std::to_string(body.size()) + "\r\nConnection: close\r\n";
  if (p.retry_after_s) text += "Retry-After: " + std::to_string(*p.retry_after_s) + "\r\n";
  return text + "\r\n" + body;
}

// Best effort and never blocking: the answer is small and the socket's buffer empty.
void send_now(int fd, const std::string& text) {
  (void)::send(fd, text.data(), text.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
}

// How long an HTTP thread waits for a keep-alive client's next request before handing the
// connection back to the loop.
constexpr auto kFollowUpWait = std::chrono::milliseconds(2);
// How often the loop looks for connections past their deadline (their precision).
constexpr auto kDeadlineScan = std::chrono::milliseconds(50);

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

}  // namespace

RequestProgress scan_request(std::string_view bytes, const RequestLimits& limits) {
  const auto crlf = bytes.find("\r\n\r\n");
  const auto lf = bytes.find("\n\n");
  const std::size_t end = std::min(crlf == std::string_view::npos ? crlf : crlf + 4,
                                   lf == std::string_view::npos ? lf : lf + 2);
  if (end == std::string_view::npos) {
    // The request line (httplib answers 414 above 8 KiB), the limit on names and values
    // together and each header's separator and line end.
    const std::size_t budget = 8192 + limits.max_header_bytes + 4 * limits.max_header_count + 4;
    return bytes.size() > budget ? RequestProgress::kHeadersTooBig : RequestProgress::kIncomplete;
  }
  std::string_view headers = bytes.substr(0, end);
  headers.remove_prefix(std::min(headers.size(), headers.find('\n') + 1));  // the request line
  std::size_t lengths = 0;
  std::size_t length = 0;
  while (!headers.empty()) {
    const auto eol = headers.find('\n');
    const std::string_view line = headers.substr(0, eol);
    headers.remove_prefix(eol == std::string_view::npos ? headers.size() : eol + 1);
    const auto colon = line.find(':');
    if (colon == std::string_view::npos) continue;
    const std::string_view name = trimmed(line.substr(0, colon));
    const std::string_view value = trimmed(line.substr(colon + 1));
    // httplib refuses (or reads) these itself: chunked bodies are refused with 411, an
    // Expect: 100-continue client waits for httplib's interim answer before its body.
    if (same_name(name, "transfer-encoding") || same_name(name, "expect")) {
      return RequestProgress::kThreadReads;
    }
    if (same_name(name, "content-length")) {
      ++lengths;
      const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), length);
      if (ec != std::errc{} || ptr != value.data() + value.size() || value.empty()) {
        return RequestProgress::kThreadReads;  // 400 from the request checks
      }
    }
  }
  if (lengths > 1 || length > limits.max_body_bytes) return RequestProgress::kThreadReads;
  return bytes.size() >= end + length ? RequestProgress::kComplete : RequestProgress::kIncomplete;
}

ConnectionManager::ConnectionManager(ConnectionLimits limits, RequestLimits request_limits,
                                     std::size_t threads, Serve serve, Refused refused)
    : limits_(limits),
      request_limits_(request_limits),
      serve_(std::move(serve)),
      refused_(std::move(refused)),
      threads_(threads) {}

ConnectionManager::~ConnectionManager() {
  stop();
}

void ConnectionManager::start() {
  epoll_fd_ = ::epoll_create1(EPOLL_CLOEXEC);
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (epoll_fd_ < 0 || wake_fd_ < 0) throw std::runtime_error("cannot create the connection loop");
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.fd = wake_fd_;
  ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, wake_fd_, &ev);
  pool_ = std::make_unique<httplib::ThreadPool>(threads_);
  loop_thread_ = std::thread([this] { loop(); });
}

void ConnectionManager::wake() {
  const std::uint64_t one = 1;
  (void)::write(wake_fd_, &one, sizeof one);
}

std::size_t ConnectionManager::open_connections() const {
  const std::lock_guard lock(mutex_);
  return open_.size();
}

void ConnectionManager::admit(int fd) {
  const std::string peer = socket_address(fd, true);
  std::optional<Problem> refusal;
  {
    const std::lock_guard lock(mutex_);
    if (stopping_ || wake_fd_ < 0) {
      refusal = make_problem(503, "shutting-down", "The server is shutting down",
                             "retry against another instance or later");
    } else if (open_.size() >= limits_.max_connections) {
      refusal = make_problem(503, "too-many-connections", "Too many connections",
                             "the server holds " + std::to_string(limits_.max_connections) +
                                 " connections at most (max_connections)");
    } else if (auto it = per_client_.find(peer);
               it != per_client_.end() && it->second >= limits_.max_connections_per_client) {
      refusal = make_problem(429, "too-many-connections", "Too many connections from one client",
                             "a client address holds " +
                                 std::to_string(limits_.max_connections_per_client) +
                                 " connections at most (max_connections_per_client)");
    } else {
      auto c = std::make_unique<Connection>();
      c->fd = fd;
      c->peer = peer;
      ++per_client_[peer];
      handed_back_.emplace_back(c.get(), true);
      open_.emplace(fd, std::move(c));
    }
  }
  if (refusal) {
    refusal->retry_after_s = retry_after_s;
    send_now(fd, raw_answer(*refusal));
    if (refused_) refused_(refusal->slug);
    ::shutdown(fd, SHUT_WR);
    ::close(fd);
    return;
  }
  wake();
}

void ConnectionManager::take_handed_back(std::vector<std::pair<Connection*, bool>>& batch) {
  batch.clear();
  {
    const std::lock_guard lock(mutex_);
    batch.swap(handed_back_);
  }
  const auto now = SteadyClock::now();
  for (auto [c, is_new] : batch) {
    epoll_event ev{};
    ev.events = EPOLLIN | EPOLLRDHUP;
    ev.data.fd = c->fd;
    if (::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, c->fd, &ev) != 0) {
      close(*c);
      continue;
    }
    waiting_.emplace(c->fd, c);
    buffered_bytes_ += c->buffer.size();
    // A new connection's first request is timed from the accept: a client that connects and
    // says nothing is a slow client too.
    c->reading = is_new || !c->buffer.empty();
    c->deadline = now + seconds(c->reading ? limits_.request_deadline_s : limits_.idle_timeout_s);
    // The request is often here already (a client writes right after connecting or after
    // the last answer; a pipelined one is buffered): no need to wait for epoll to say so.
    if (c->buffer.empty()) {
      read_from(*c);
    } else {
      judge(*c, false);
    }
  }
}

void ConnectionManager::loop() {
  std::array<epoll_event, 64> events{};
  std::vector<std::pair<Connection*, bool>> batch;
  std::vector<Connection*> expired;
  auto next_scan = SteadyClock::now();
  for (;;) {
    const int n = ::epoll_wait(epoll_fd_, events.data(), static_cast<int>(events.size()), 100);
    {
      const std::lock_guard lock(mutex_);
      if (stopping_) break;
    }
    // The wake-up is consumed before the hand-backs are taken, never after: a connection
    // handed back in between then wakes the next epoll_wait instead of waiting out its timeout.
    std::uint64_t wakes = 0;
    (void)::read(wake_fd_, &wakes, sizeof wakes);
    take_handed_back(batch);
    for (int i = 0; i < n; ++i) {
      const int fd = events[static_cast<std::size_t>(i)].data.fd;
      if (fd == wake_fd_) continue;
      if (auto it = waiting_.find(fd); it != waiting_.end()) read_from(*it->second);
    }
    // Deadlines are checked every kDeadlineScan, not on every wake-up: under load the loop
    // wakes thousands of times a second and the scan walks every waiting connection.
    const auto now = SteadyClock::now();
    if (now < next_scan) continue;
    next_scan = now + kDeadlineScan;
    expired.clear();
    for (const auto& [fd, c] : waiting_) {
      if (c->deadline <= now) expired.push_back(c);
    }
    for (Connection* c : expired) {
      if (c->reading) {
        answer_and_close(*c, 408, "request-timeout", "The request took too long",
                         "a request's headers and body must arrive within " +
                             std::to_string(limits_.request_deadline_s) +
                             " s (request_deadline_s)");
      } else {
        unwait(*c);
        close(*c);  // an idle keep-alive connection: nothing to answer
      }
    }
  }
  for (auto& [fd, c] : waiting_) {
    ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, fd, nullptr);
    close(*c);
  }
  waiting_.clear();
  buffered_bytes_ = 0;
}

void ConnectionManager::read_from(Connection& c) {
  std::array<char, 16384> chunk{};
  const ssize_t n = ::recv(c.fd, chunk.data(), chunk.size(), MSG_DONTWAIT);
  bool eof = false;
  if (n > 0) {
    if (!c.reading) {
      c.reading = true;
      c.deadline = SteadyClock::now() + seconds(limits_.request_deadline_s);
    }
    c.buffer.append(chunk.data(), static_cast<std::size_t>(n));
    buffered_bytes_ += static_cast<std::size_t>(n);
  } else if (n == 0) {
    eof = true;
  } else if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
    return;
  } else {
    eof = true;  // reset by the client
    c.buffer.clear();
  }
  judge(c, eof);
}

void ConnectionManager::judge(Connection& c, bool eof) {
  switch (scan_request(c.buffer, request_limits_)) {
    case RequestProgress::kComplete:
    case RequestProgress::kThreadReads:
      dispatch(c);
      return;
    case RequestProgress::kHeadersTooBig:
      answer_and_close(c, 431, "headers-too-large", "Request headers too large",
                       "request headers must stay within " +
                           std::to_string(request_limits_.max_header_bytes) +
                           " bytes (max_header_bytes)");
      return;
    case RequestProgress::kIncomplete:
      if (eof) {
        unwait(c);
        close(c);
      } else if (buffered_bytes_ > limits_.max_buffered_bytes) {
        dispatch(c);  // its thread reads the rest, under the same deadline
      }
      return;
  }
}

void ConnectionManager::unwait(Connection& c) {
  ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, c.fd, nullptr);
  waiting_.erase(c.fd);
  buffered_bytes_ -= std::min(buffered_bytes_, c.buffer.size());
}

ConnectionManager::FollowUp ConnectionManager::follow_up(Connection& c) {
  if (scan_request(c.buffer, request_limits_) == RequestProgress::kComplete)
    return FollowUp::kReady;
  const bool was_idle = c.buffer.empty();
  if (!wait_for(c.fd, POLLIN, SteadyClock::now() + kFollowUpWait)) return FollowUp::kNotYet;
  std::array<char, 16384> chunk{};
  const ssize_t n = ::recv(c.fd, chunk.data(), chunk.size(), MSG_DONTWAIT);
  if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
    return FollowUp::kClosed;
  }
  if (n > 0) {
    c.buffer.append(chunk.data(), static_cast<std::size_t>(n));
    if (was_idle) {
      c.reading = true;
      c.deadline = SteadyClock::now() + seconds(limits_.request_deadline_s);
    }
  }
  return scan_request(c.buffer, request_limits_) == RequestProgress::kComplete ? FollowUp::kReady
                                                                               : FollowUp::kNotYet;
}

void ConnectionManager::dispatch(Connection& c) {
  unwait(c);
  pool_->enqueue([this, conn = &c] {
    for (;;) {
      bool last = conn->requests + 1 >= limits_.max_requests_per_connection;
      {
        const std::lock_guard lock(mutex_);
        last = last || stopping_;
      }
      bool keep = false;
      try {
        keep = serve_(*conn, last);
      } catch (...) {
        keep = false;  // httplib answers handler exceptions itself; anything else ends it
      }
      ++conn->requests;
      if (!keep || last) {
        close(*conn);
        return;
      }
      // Most clients send their next request as soon as they have the answer: it is answered
      // right here, which costs less than a trip through the loop (a cached plan at 32
      // keep-alive clients: docs/benchmarks.md). Anything else goes back to the loop.
      const FollowUp next = follow_up(*conn);
      if (next == FollowUp::kClosed) {
        close(*conn);
        return;
      }
      if (next == FollowUp::kNotYet) break;
    }
    bool handed_back = false;
    {
      const std::lock_guard lock(mutex_);
      if (!stopping_) {
        handed_back_.emplace_back(conn, false);
        handed_back = true;
      }
    }
    if (handed_back) {
      wake();
    } else {
      close(*conn);
    }
  });
}

void ConnectionManager::answer_and_close(Connection& c, int status, const std::string& slug,
                                         const std::string& title, const std::string& detail) {
  unwait(c);
  send_now(c.fd, raw_answer(make_problem(status, slug, title, detail)));
  if (refused_) refused_(slug);
  close(c);
}

void ConnectionManager::close(Connection& c) {
  const int fd = c.fd;
  // The answer goes first; what the client still sends is read off so that closing does not
  // reset the connection under the answer (a reset discards it at the client).
  ::shutdown(fd, SHUT_WR);
  std::array<char, 4096> sink{};
  for (int i = 0; i < 16 && ::recv(fd, sink.data(), sink.size(), MSG_DONTWAIT) > 0; ++i) {
  }
  std::unique_ptr<Connection> owned;
  {
    const std::lock_guard lock(mutex_);
    if (auto it = per_client_.find(c.peer); it != per_client_.end() && --it->second == 0) {
      per_client_.erase(it);
    }
    if (auto it = open_.find(fd); it != open_.end()) {
      owned = std::move(it->second);
      open_.erase(it);
    }
  }
  ::close(fd);
}

void ConnectionManager::stop() {
  {
    const std::lock_guard lock(mutex_);
    if (stopping_) return;
    stopping_ = true;
  }
  if (loop_thread_.joinable()) {
    wake();
    loop_thread_.join();
  }
  if (pool_) {
    pool_->shutdown();  // the requests being answered finish; their connections close
    pool_.reset();
  }
  std::vector<std::pair<Connection*, bool>> left;
  {
    const std::lock_guard lock(mutex_);
    left.swap(handed_back_);
  }
  for (auto [c, is_new] : left) close(*c);
  if (wake_fd_ >= 0) ::close(wake_fd_);
  if (epoll_fd_ >= 0) ::close(epoll_fd_);
  wake_fd_ = epoll_fd_ = -1;
}

}  // namespace pitwall::server
