#include "server/request_limits.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <vector>

#include <nlohmann/json.hpp>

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

using nlohmann::json;

// Counts what check_json_body limits while nlohmann's parser walks the body; returning false
// stops the parse at the first refusal, so a hostile body costs one pass up to that point.
class BodyLimitsSax {
 public:
  explicit BodyLimitsSax(const RequestLimits& limits) : limits_(limits) {}

  std::optional<Problem> problem;

  bool null() { return value(); }
  bool boolean(bool) { return value(); }
  bool number_integer(json::number_integer_t) { return value(); }
  bool number_unsigned(json::number_unsigned_t) { return value(); }
  bool number_float(json::number_float_t x, const json::string_t&) {
    if (!std::isfinite(x)) return out_of_range(path(false));
    return value();
  }
  bool string(json::string_t& s) {
    if (!value()) return false;
    return short_string(s, path(false));
  }
  bool binary(json::binary_t&) { return value(); }
  bool start_object(std::size_t) { return value() && open(false); }
  bool key(json::string_t& k) {
    frames_.back().key = k;
    return short_string(k, path(false));
  }
  bool end_object() {
    frames_.pop_back();
    return true;
  }
  bool start_array(std::size_t) { return value() && open(true); }
  bool end_array() {
    frames_.pop_back();
    return true;
  }
  bool parse_error(std::size_t position, const std::string&, const json::exception& e) {
    // 406: a number beyond double's range ("1e400"); the value it was to be has no item yet.
    if (e.id == 406) return out_of_range(path(true));
    problem = make_problem(400, "malformed-json", "The request body is not valid JSON",
                           "JSON parse error at byte " + std::to_string(position));
    return false;
  }

 private:
  struct Frame {
    bool array = false;
    std::size_t items = 0;  // values seen so far in an array
    std::string key;        // the member being read in an object
  };

  // The JSON pointer of the value being read; `pending`: one whose array item is not yet
  // counted (a number the lexer refused).
  std::string path(bool pending) const {
    std::string out;
    for (const auto& f : frames_) {
      out += '/';
      if (f.array) {
        out += std::to_string(pending && &f == &frames_.back() ? f.items : f.items - 1);
      } else {
        for (const char c : f.key) out += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
      }
    }
    return out;
  }

  bool value() {
    if (++values_ > limits_.max_json_values) {
      return refuse(path(true),
                    "has more than " + std::to_string(limits_.max_json_values) + " JSON values",
                    "<= " + std::to_string(limits_.max_json_values) + " values");
    }
    if (!frames_.empty() && frames_.back().array &&
        ++frames_.back().items > limits_.max_json_array_items) {
      frames_.pop_back();  // so that the pointer names the array itself
      return refuse(
          path(false),
          "is an array of more than " + std::to_string(limits_.max_json_array_items) + " items",
          "<= " + std::to_string(limits_.max_json_array_items) + " items");
    }
    return true;
  }

  bool open(bool array) {
    frames_.push_back({array, 0, {}});
    if (frames_.size() > limits_.max_json_depth) {
      frames_.pop_back();
      return refuse(
          path(false),
          "nests arrays and objects more than " + std::to_string(limits_.max_json_depth) + " deep",
          "depth <= " + std::to_string(limits_.max_json_depth));
    }
    return true;
  }

  bool short_string(const std::string& s, const std::string& at) {
    if (s.size() <= limits_.max_json_string_bytes) return true;
    return refuse(
        at, "is a string of more than " + std::to_string(limits_.max_json_string_bytes) + " bytes",
        "<= " + std::to_string(limits_.max_json_string_bytes) + " bytes");
  }

  bool refuse(const std::string& at, const std::string& message, const std::string& limit) {
    problem = make_problem(400, "body-too-complex", "The request body exceeds a JSON limit",
                           (at.empty() ? std::string("the body") : at) + " " + message);
    problem->errors = json::array(
        {{{"path", at}, {"field", "request body"}, {"message", message}, {"limit", limit}}});
    return false;
  }

  bool out_of_range(const std::string& at) {
    problem = make_problem(400, "invalid-field", "The request has invalid fields",
                           at + ": is a number out of range");
    problem->errors =
        json::array({{{"path", at},
                      {"field", "request body" + (at.empty() ? "" : ": " + at.substr(1))},
                      {"message", "is a number out of range"},
                      {"limit", "a finite number"}}});
    return false;
  }

  const RequestLimits& limits_;
  std::vector<Frame> frames_;
  std::size_t values_ = 0;
};

}  // namespace

std::optional<Problem> check_json_body(const std::string& body, const RequestLimits& limits) {
  BodyLimitsSax sax(limits);
  json::sax_parse(body, &sax);
  return sax.problem;
}

std::optional<Problem> check_request(const httplib::Request& req, const ServerConfig& config) {
  const auto& limits = config.limits;
  std::size_t header_bytes = 0;
  for (const auto& [k, v] : req.headers) header_bytes += k.size() + v.size() + 4;
  if (req.headers.size() > limits.max_header_count || header_bytes > limits.max_header_bytes) {
    return make_problem(431, "headers-too-large", "Request header fields too large",
                        "at most " + std::to_string(limits.max_header_count) + " headers and " +
                            std::to_string(limits.max_header_bytes) + " bytes of headers");
  }
  const bool write = req.method == "POST" || req.method == "PUT" || req.method == "PATCH" ||
                     req.method == "DELETE";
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
