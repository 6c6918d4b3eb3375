#include "server/request_limits.hpp"

#include <algorithm>
#include <cctype>

namespace pitwall::server {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Constant-time comparison, so the token cannot be guessed byte by byte from timings.
bool same_secret(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  }
  return diff == 0;
}

}  // namespace

std::optional<Problem> check_request(const httplib::Request& req, const ServerConfig& config) {
  const auto& limits = config.limits;
  std::size_t header_bytes = 0;
  for (const auto& [k, v] : req.headers) header_bytes += k.size() + v.size() + 4;
  if (req.headers.size() > limits.max_header_count || header_bytes > limits.max_header_bytes) {
    return make_problem(431, "headers-too-large", "Request header fields too large",
                        "at most " + std::to_string(limits.max_header_count) + " headers and " +
                            std::to_string(limits.max_header_bytes) + " bytes of headers");
  }
  const bool write = req.method == "POST" || req.method == "PUT" || req.method == "PATCH";
  if (req.has_header("Transfer-Encoding")) {
    return make_problem(411, "length-required", "Length required",
                        "request bodies must have a Content-Length; Transfer-Encoding is refused");
  }
  const auto lengths = req.get_header_value_count("Content-Length");
  if (lengths > 1) {
    return make_problem(400, "malformed-request", "Malformed request",
                        "more than one Content-Length header");
  }
  std::size_t length = 0;
  if (lengths == 1) {
    const auto text = req.get_header_value("Content-Length");
    if (text.empty() || text.size() > 19 ||
        !std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); })) {
      return make_problem(400, "malformed-request", "Malformed request",
                          "Content-Length must be a decimal number of bytes");
    }
    length = static_cast<std::size_t>(std::stoull(text));
  }
  // No Content-Length (and no Transfer-Encoding): no body (RFC 9112 §6.3), like Length: 0.
  if (length > limits.max_body_bytes) {
    auto p = make_problem(
        413, "payload-too-large", "Payload too large",
        "request bodies are limited to " + std::to_string(limits.max_body_bytes) + " bytes");
    p.errors = nlohmann::json::array({{{"path", ""},
                                       {"field", "Content-Length"},
                                       {"message", "too large"},
                                       {"limit", "<= " + std::to_string(limits.max_body_bytes)}}});
    return p;
  }
  if (!write && length > 0) {
    return make_problem(400, "malformed-request", "Malformed request",
                        req.method + " requests take no body");
  }
  if (write && length > 0) {
    const auto type = lower(req.get_header_value("Content-Type"));
    const auto base = type.substr(0, type.find(';'));
    if (base != "application/json") {
      return make_problem(415, "unsupported-media-type", "Unsupported media type",
                          "request bodies must be application/json");
    }
  }
  if (write && !config.token.empty()) {
    const auto auth = req.get_header_value("Authorization");
    const std::string prefix = "Bearer ";
    if (auth.rfind(prefix, 0) != 0 || !same_secret(auth.substr(prefix.size()), config.token)) {
      return make_problem(401, "unauthorized", "Unauthorized",
                          "writes need the header Authorization: Bearer <token>");
    }
  }
  return std::nullopt;
}

}  // namespace pitwall::server
