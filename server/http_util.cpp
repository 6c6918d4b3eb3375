#include "server/http_util.hpp"

#include <fstream>
#include <random>

#include "storage/database.hpp"

namespace pitwall::server {

using nlohmann::json;

RequestState& request_state() {
  thread_local RequestState state;
  return state;
}

std::string json_text(const json& body) {
  // Invalid UTF-8 in stored strings must not throw on the way out: replace it.
  return body.dump(-1, ' ', false, json::error_handler_t::replace);
}

void send_json_text(httplib::Response& res, int status, const std::string& text) {
  res.status = status;
  res.set_content(text, "application/json");
}

void send_json(httplib::Response& res, int status, const json& body) {
  send_json_text(res, status, json_text(body));
}

void send_problem(httplib::Response& res, const Problem& p) {
  res.status = p.status;
  if (p.retry_after_s) res.set_header("Retry-After", std::to_string(*p.retry_after_s));
  if (p.status == 401) res.set_header("WWW-Authenticate", "Bearer");
  res.set_content(p.to_json().dump(-1, ' ', false, json::error_handler_t::replace),
                  "application/problem+json");
}

void add_route(httplib::Server& http, Context& ctx, Method method, const std::string& pattern,
               const std::string& route, Handler handler) {
  auto wrapped = [&ctx, route, handler = std::move(handler)](const httplib::Request& req,
                                                             httplib::Response& res) {
    request_state().route = route;
    try {
      handler(req, res);
    } catch (const HttpError& e) {
      send_problem(res, e.problem());
    } catch (const engine::InputError& e) {
      send_problem(res, problem_from_input_error(e));
    } catch (const storage::StorageError& e) {
      ctx.log(
          {{"level", "error"}, {"request_id", request_state().request_id}, {"error", e.what()}});
      auto p = make_problem(503, "storage-unavailable", "The database is unavailable",
                            "the request was not stored; retry later");
      p.retry_after_s = ctx.config.retry_after_s;
      send_problem(res, p);
    } catch (const std::exception& e) {
      ctx.log(
          {{"level", "error"}, {"request_id", request_state().request_id}, {"error", e.what()}});
      send_problem(res, make_problem(500, "internal-error", "Internal error",
                                     "an unexpected error was logged with the request id"));
    }
  };
  if (method == Method::kGet) {
    http.Get(pattern, wrapped);
  } else {
    http.Post(pattern, wrapped);
  }
}

json json_body(const httplib::Request& req) {
  json body;
  try {
    body = json::parse(req.body);
  } catch (const json::parse_error& e) {
    auto p = make_problem(400, "malformed-json", "The request body is not valid JSON",
                          "JSON parse error at byte " + std::to_string(e.byte));
    throw HttpError(p);
  }
  if (!body.is_object()) {
    fail(400, "malformed-json", "The request body must be a JSON object",
         "got a JSON " + std::string(body.type_name()));
  }
  return body;
}

std::int64_t query_int(const httplib::Request& req, const std::string& name, std::int64_t fallback,
                       std::int64_t lo, std::int64_t hi) {
  if (!req.has_param(name.c_str())) return fallback;
  const auto text = req.get_param_value(name.c_str());
  std::int64_t v = 0;
  std::size_t used = 0;
  try {
    v = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || v < lo || v > hi) {
    Problem p = make_problem(400, "invalid-field", "Invalid query parameter",
                             "query parameter " + name + " must be a whole number in range");
    p.errors = json::array({{{"path", ""},
                             {"field", "?" + name},
                             {"message", "must be a whole number"},
                             {"limit", std::to_string(lo) + ".." + std::to_string(hi)}}});
    throw HttpError(p);
  }
  return v;
}

std::string query_text(const httplib::Request& req, const std::string& name) {
  return req.has_param(name.c_str()) ? req.get_param_value(name.c_str()) : std::string();
}

std::string random_id() {
  static thread_local std::random_device rd;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (int i = 0; i < 4; ++i) {
    auto v = rd();
    for (int k = 0; k < 8; ++k) {
      out += kHex[v & 0xf];
      v >>= 4;
    }
  }
  return out;
}

void not_found(const std::string& what, const std::string& id) {
  // The id is echoed only when it is one of ours in form (hex), never arbitrary input.
  bool hex = !id.empty() && id.size() <= 64;
  for (const char c : id) hex = hex && std::isxdigit(static_cast<unsigned char>(c));
  fail(404, "not-found", "Not found", "no " + what + (hex ? " with id " + id : " with that id"));
}

}  // namespace pitwall::server
