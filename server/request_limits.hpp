#pragma once
// Request limits, checked in httplib's pre-routing handler, i.e. after the headers are read and
// BEFORE the body is: Debian's cpp-httplib 0.11.4 enforces its payload limit only when
// Content-Length is present and reads chunked bodies into memory, so bodies are accepted only
// with exactly one Content-Length within the limit and no Transfer-Encoding (a request with
// neither has no body, RFC 9112 §6.3: the server then reads none); header count and
// size are capped; bodies must be application/json; writes need the bearer token when one is
// configured. A refused request is answered with Connection: close (its body is never read).
#include <optional>

#include <httplib.h>

#include "server/config.hpp"
#include "server/problem.hpp"

namespace pitwall::server {

std::optional<Problem> check_request(const httplib::Request& req, const ServerConfig& config);

}  // namespace pitwall::server
