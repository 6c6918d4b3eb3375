// The connection layer (server/connection_manager.hpp) against a real server on loopback: slow
// clients hold no HTTP thread, a request has one deadline for its headers and body, connections
// are bounded in total and per client address, and pipelined requests are all answered.
#include "tests/server/server_support.hpp"

#include <gtest/gtest.h>

#include "server/connection_manager.hpp"

namespace pitwall::server_test {
namespace {

using server::RequestProgress;
using server::scan_request;
using Clock = std::chrono::steady_clock;

TEST(ScanRequest, JudgesWhatHasArrived) {
  const server::RequestLimits limits;
  EXPECT_EQ(scan_request("GET /healthz HTTP/1.1\r\nHost: x\r\n", limits),
            RequestProgress::kIncomplete);
  EXPECT_EQ(scan_request("GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n", limits),
            RequestProgress::kComplete);
  EXPECT_EQ(scan_request("GET /healthz HTTP/1.1\nHost: x\n\n", limits), RequestProgress::kComplete);
  const std::string post = "POST /v1/laps HTTP/1.1\r\ncontent-LENGTH: 5\r\n\r\n";
  EXPECT_EQ(scan_request(post + "{\"a\"", limits), RequestProgress::kIncomplete);
  EXPECT_EQ(scan_request(post + "{\"a\":", limits), RequestProgress::kComplete);
  // httplib and the request checks answer these: the thread reads (or refuses) the body.
  EXPECT_EQ(scan_request("POST / HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n", limits),
            RequestProgress::kThreadReads);
  EXPECT_EQ(
      scan_request("POST / HTTP/1.1\r\nContent-Length: 1\r\nContent-Length: 1\r\n\r\n", limits),
      RequestProgress::kThreadReads);
  EXPECT_EQ(scan_request("POST / HTTP/1.1\r\nContent-Length: 1x\r\n\r\n", limits),
            RequestProgress::kThreadReads);
  EXPECT_EQ(
      scan_request("POST / HTTP/1.1\r\nExpect: 100-continue\r\nContent-Length: 9\r\n\r\n", limits),
      RequestProgress::kThreadReads);
  EXPECT_EQ(scan_request("POST / HTTP/1.1\r\nContent-Length: 999999999999\r\n\r\n", limits),
            RequestProgress::kThreadReads);
  EXPECT_EQ(scan_request("GET / HTTP/1.1\r\nX: " + std::string(40000, 'a'), limits),
            RequestProgress::kHeadersTooBig);
}

// A connection from a chosen loopback address (127.0.0.0/8 all reaches the server on
// 127.0.0.1), so that many clients can be told apart by address.
int connect_from(int port, const std::string& from) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in local{};
  local.sin_family = AF_INET;
  ::inet_pton(AF_INET, from.c_str(), &local.sin_addr);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&local), sizeof local) != 0 ||
      ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

void send_all(int fd, const std::string& bytes) {
  (void)::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
}

// What arrives on fd within `seconds` or until the peer closes.
std::string read_until_closed(int fd, double seconds) {
  std::string out;
  const auto until = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < until) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    char buf[4096];
    const auto n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  return out;
}

// How long GET /healthz took from a new client; 99 when it was not answered within 5 s.
double healthz_seconds(int port) {
  const auto t0 = Clock::now();
  httplib::Client c("127.0.0.1", port);
  c.set_connection_timeout(5, 0);
  c.set_read_timeout(5, 0);
  const auto r = c.Get("/healthz");
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  return r && r->status == 200 ? s : 99.0;
}

TEST(Connections, SlowClientsHoldNoThread) {
  // Fewer HTTP threads than slow clients: were a slow client to hold a thread, new clients
  // would wait.
  TestServer s("connections-slow", 1, 1, "", [](server::ServerConfig& c) { c.http_threads = 8; });
  std::vector<int> slow;
  for (int i = 0; i < 200; ++i) {
    const int fd = connect_from(s.port, "127.0.0." + std::to_string(10 + i / 20));
    ASSERT_GE(fd, 0);
    send_all(fd, "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n");
    slow.push_back(fd);
  }
  // Each sends one more header line a second, never the end of its headers.
  double worst = 0;
  for (int round = 0; round < 3; ++round) {
    for (const int fd : slow) send_all(fd, "X-Slow: " + std::to_string(round) + "\r\n");
    worst = std::max(worst, healthz_seconds(s.port));
    std::this_thread::sleep_for(std::chrono::milliseconds(700));
  }
  // Slow clients holding threads would keep a new client waiting until their request deadline
  // (10 s) cut them, past healthz_seconds' 5 s: a loaded machine may take a while, not that long.
  EXPECT_LT(worst, 3.0) << "/healthz for a new client with 200 slow clients open";
  EXPECT_EQ(s.server->context().accepting.load(), true);
  for (const int fd : slow) ::close(fd);
}

TEST(Connections, OneDeadlineForAWholeRequest) {
  TestServer s("connections-deadline", 1, 1, "",
               [](server::ServerConfig& c) { c.connections.request_deadline_s = 1.5; });
  // A header line every 0.3 s: no single read waits long, the request as a whole does. The
  // clock starts before the connection, so the server's deadline cannot have started earlier.
  const auto t0 = Clock::now();
  const int fd = connect_from(s.port, "127.0.0.1");
  ASSERT_GE(fd, 0);
  send_all(fd, "GET /healthz HTTP/1.1\r\n");
  std::string answer;
  while (answer.empty() && Clock::now() - t0 < std::chrono::seconds(60)) {
    send_all(fd, "X-Slow: 1\r\n");
    answer = read_until_closed(fd, 0.3);
  }
  const double took = std::chrono::duration<double>(Clock::now() - t0).count();
  ::close(fd);
  ASSERT_EQ(status_of(answer), 408) << answer;
  EXPECT_NE(answer.find("application/problem+json"), std::string::npos);
  EXPECT_NE(answer.find("request_deadline_s"), std::string::npos);
  // Not before the configured 1.5 s, and below the default 10 s: it was the configured deadline.
  EXPECT_GE(took, 1.5);
  EXPECT_LT(took, 9.0);

  // A body that trickles is cut by the same deadline.
  const int body = connect_from(s.port, "127.0.0.1");
  send_all(body,
           "POST /v1/laps HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
           "Content-Length: 100\r\n\r\n{");
  std::string cut;
  const auto body_t0 = Clock::now();
  while (cut.empty() && Clock::now() - body_t0 < std::chrono::seconds(60)) {
    send_all(body, " ");
    cut = read_until_closed(body, 0.3);
  }
  ::close(body);
  EXPECT_EQ(status_of(cut), 408) << cut;
}

TEST(Connections, BoundedPerClientAndInTotal) {
  TestServer s("connections-limits", 1, 1, "", [](server::ServerConfig& c) {
    c.connections.max_connections = 12;
    c.connections.max_connections_per_client = 4;
  });
  std::vector<int> held;
  for (int i = 0; i < 4; ++i) held.push_back(connect_from(s.port, "127.0.0.30"));
  // Until the server has taken the four in (60 s: a slow, instrumented build on a loaded machine).
  std::string refused;
  const auto t0 = Clock::now();
  while (status_of(refused) != 429 && Clock::now() - t0 < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const int fifth = connect_from(s.port, "127.0.0.30");
    send_all(fifth, "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    refused = read_until_closed(fifth, 3);
    ::close(fifth);
  }
  EXPECT_EQ(status_of(refused), 429) << refused;
  EXPECT_NE(refused.find("max_connections_per_client"), std::string::npos);
  EXPECT_NE(refused.find("Retry-After"), std::string::npos);
  // Another address still gets in.
  EXPECT_LT(healthz_seconds(s.port), 99.0);

  for (int i = 0; i < 8; ++i)
    held.push_back(connect_from(s.port, "127.0.0." + std::to_string(31 + i)));
  // The server may still be accepting the held ones (a slow, instrumented build): a newcomer
  // it admits gets no answer, and the next one is tried.
  std::string full;
  const auto full_t0 = Clock::now();
  while (full.empty() && Clock::now() - full_t0 < std::chrono::seconds(60)) {
    const int over = connect_from(s.port, "127.0.0.50");
    full = read_until_closed(over, 1);
    ::close(over);
  }
  EXPECT_EQ(status_of(full), 503) << full;
  EXPECT_NE(full.find("too-many-connections"), std::string::npos);
  for (const int fd : held) ::close(fd);
  // Closed connections free their places.
  bool served = false;
  const auto freed_t0 = Clock::now();
  while (!served && Clock::now() - freed_t0 < std::chrono::seconds(60)) {
    served = healthz_seconds(s.port) < 99.0;
    if (!served) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(served);
}

TEST(Connections, PipelinedRequestsAreAllAnswered) {
  TestServer s("connections-pipeline", 1, 1);
  const int fd = connect_from(s.port, "127.0.0.1");
  const std::string one = "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  send_all(fd, one + one + "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
  const std::string answers = read_until_closed(fd, 60);
  ::close(fd);
  std::size_t count = 0;
  for (auto at = answers.find("HTTP/1.1 200"); at != std::string::npos;
       at = answers.find("HTTP/1.1 200", at + 1)) {
    ++count;
  }
  EXPECT_EQ(count, 3u) << answers;
}

TEST(Connections, AKeepAliveConnectionNeverWaitsForTheLoopsTimeout) {
  // A connection handed back by its thread wakes the connection loop at once: had the wake-up
  // been lost, most requests would wait out the loop's 100 ms poll (measured: 68 per second).
  TestServer s("connections-keepalive", 1, 1);
  httplib::Client c("127.0.0.1", s.port);
  c.set_keep_alive(true);
  const auto t0 = Clock::now();
  for (int i = 0; i < 100; ++i) {
    const auto r = c.Get("/healthz");
    ASSERT_TRUE(r && r->status == 200) << i;
  }
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 1.0);
}

TEST(Connections, IdleKeepAliveConnectionsAreClosed) {
  TestServer s("connections-idle", 1, 1, "",
               [](server::ServerConfig& c) { c.connections.idle_timeout_s = 0.5; });
  const int fd = connect_from(s.port, "127.0.0.1");
  send_all(fd, "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  const auto t0 = Clock::now();
  const std::string answer = read_until_closed(fd, 60);
  const double open_s = std::chrono::duration<double>(Clock::now() - t0).count();
  ::close(fd);
  EXPECT_EQ(status_of(answer), 200);
  // Below the default 5 s: it was the configured 0.5 s that closed it.
  EXPECT_LT(open_s, 4.0) << "the idle connection should close after 0.5 s";
}

}  // namespace
}  // namespace pitwall::server_test
