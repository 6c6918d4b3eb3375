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

// The request-body gate, run on every POST body before its handler sees it: one pass of
// nlohmann's SAX parser (iterative, it builds nothing) that refuses, with the JSON pointer of
// the offending value, a body nested deeper than limits.max_json_depth, with more than
// max_json_values values, an array longer than max_json_array_items or a string or key longer
// than max_json_string_bytes (400 body-too-complex), a number out of double's range (400
// invalid-field: nlohmann would throw out_of_range) and text that is not JSON (400
// malformed-json with the byte). A body that passes is parsed once by json_body.
std::optional<Problem> check_json_body(const std::string& body, const RequestLimits& limits);

}  // namespace pitwall::server
