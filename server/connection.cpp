#include "server/connection.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

namespace pitwall::server {

bool wait_for(int fd, short events, SteadyClock::time_point deadline) {
  for (;;) {
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - SteadyClock::now());
    if (left.count() <= 0) return false;
    pollfd p{fd, events, 0};
    const int n = ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1 << 30)));
    if (n > 0) return (p.revents & (events | POLLHUP | POLLERR)) != 0;
    if (n < 0 && errno != EINTR) return false;
  }
}

std::string socket_address(int fd, bool peer, int* port) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  auto* sa = reinterpret_cast<sockaddr*>(&addr);
  if ((peer ? ::getpeername(fd, sa, &len) : ::getsockname(fd, sa, &len)) != 0) return "";
  std::array<char, INET6_ADDRSTRLEN> text{};
  if (addr.ss_family == AF_INET) {
    const auto* in = reinterpret_cast<const sockaddr_in*>(&addr);
    if (port) *port = ntohs(in->sin_port);
    ::inet_ntop(AF_INET, &in->sin_addr, text.data(), text.size());
  } else if (addr.ss_family == AF_INET6) {
    const auto* in6 = reinterpret_cast<const sockaddr_in6*>(&addr);
    if (port) *port = ntohs(in6->sin6_port);
    ::inet_ntop(AF_INET6, &in6->sin6_addr, text.data(), text.size());
  }
  return text.data();
}

bool ConnectionStream::is_readable() const {
  return consumed_ < c_.buffer.size() || wait_for(c_.fd, POLLIN, c_.deadline);
}

bool ConnectionStream::is_writable() const {
  return wait_for(c_.fd, POLLOUT, answer_deadline());
}

ssize_t ConnectionStream::read(char* ptr, size_t size) {
  if (consumed_ < c_.buffer.size()) {
    const std::size_t n = std::min(size, c_.buffer.size() - consumed_);
    std::memcpy(ptr, c_.buffer.data() + consumed_, n);
    consumed_ += n;
    return static_cast<ssize_t>(n);
  }
  for (;;) {
    const ssize_t n = ::recv(c_.fd, ptr, size, MSG_DONTWAIT);
    if (n >= 0) return n;
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) return -1;
    // The request's deadline bounds the whole request, not each read.
    if (!wait_for(c_.fd, POLLIN, c_.deadline)) return -1;
  }
}

ssize_t ConnectionStream::write(const char* ptr, size_t size) {
  const auto deadline = answer_deadline();
  for (;;) {
    const ssize_t n = ::send(c_.fd, ptr, size, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n >= 0) return n;
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) return -1;
    if (!wait_for(c_.fd, POLLOUT, deadline)) return -1;
  }
}

SteadyClock::time_point ConnectionStream::answer_deadline() const {
  if (answer_deadline_ == SteadyClock::time_point{})
    answer_deadline_ = SteadyClock::now() + answer_time_;
  return answer_deadline_;
}

void ConnectionStream::get_remote_ip_and_port(std::string& ip, int& port) const {
  ip = socket_address(c_.fd, true, &port);
}

void ConnectionStream::get_local_ip_and_port(std::string& ip, int& port) const {
  ip = socket_address(c_.fd, false, &port);
}

}  // namespace pitwall::server
