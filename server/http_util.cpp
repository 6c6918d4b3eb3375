#include "server/http_util.hpp"

#include <filesystem>
#include <fstream>
#include <memory>
#include <random>

#include "server/objects.hpp"
#include "server/request_limits.hpp"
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

namespace {

// A problem's texts may quote a use case's messages, which name the files they read: the
// server's paths never reach a client (the last line of defence; handlers name fields).
void hide_paths_in_strings(json& node) {
  if (node.is_string()) {
    node = hide_paths_in_text(node.get<std::string>());
  } else if (node.is_structured()) {
    for (auto& v : node) hide_paths_in_strings(v);
  }
}

}  // namespace

void send_problem(httplib::Response& res, const Problem& p) {
  res.status = p.status;
  if (p.retry_after_s) res.set_header("Retry-After", std::to_string(*p.retry_after_s));
  if (p.status == 401) res.set_header("WWW-Authenticate", "Bearer");
  auto doc = p.to_json();
  hide_paths_in_strings(doc);
  res.set_content(doc.dump(-1, ' ', false, json::error_handler_t::replace),
                  "application/problem+json");
}

void send_static(httplib::Response& res, const std::string& body, const std::string& type) {
  const auto& ranges = request_state().ranges;
  const auto size = static_cast<long long>(body.size());
  if (ranges.empty()) {
    res.status = 200;
    res.set_content(body, type);
    return;
  }
  // httplib's pairs: {first, last}, -1 for an absent bound ("-500": the last 500 bytes).
  long long first = ranges.front().first;
  long long last = ranges.front().second;
  if (first < 0 && last >= 0) {
    first = std::max(0LL, size - last);
    last = size - 1;
  } else if (last < 0 || last >= size) {
    last = size - 1;
  }
  if (ranges.size() > 1 || first < 0 || first >= size || first > last) {
    res.set_header("Content-Range", "bytes */" + std::to_string(size));
    send_problem(
        res, make_problem(416, "range-not-satisfiable", "Range not satisfiable",
                          ranges.size() > 1 ? "at most one byte range is served"
                                            : "the range lies outside the " + std::to_string(size) +
                                                  " bytes of the file"));
    return;
  }
  res.status = 206;
  res.set_header("Content-Range", "bytes " + std::to_string(first) + "-" + std::to_string(last) +
                                      "/" + std::to_string(size));
  res.set_content(
      body.substr(static_cast<std::size_t>(first), static_cast<std::size_t>(last - first + 1)),
      type);
}

void close_after_answer(const httplib::Request& req, httplib::Response& res) {
  // httplib writes "Connection: close" (and no Keep-Alive) when the request's first Connection
  // header says close; a client's own "keep-alive" would come first, so it is replaced.
  auto& headers = const_cast<httplib::Request&>(req).headers;
  headers.erase("Connection");
  headers.emplace("Connection", "close");
  // httplib writes no body for HEAD, so the provider would not run and the connection would
  // stay open on the unread body: the refusal is answered as for GET (a HEAD client ignores
  // the bytes after the headers, and the connection ends right after them).
  if (req.method == "HEAD") const_cast<httplib::Request&>(req).method = "GET";
  auto body = std::make_shared<std::string>(std::move(res.body));
  res.body.clear();
  const auto type = res.get_header_value("Content-Type");
  res.headers.erase("Content-Type");
  res.set_content_provider(body->size(), type,
                           [body](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                             sink.write(body->data() + offset, length);
                             return false;  // all written: the failure only ends the connection
                           });
}

namespace {

// Every storage failure of a route (the database refusing a write, a stored file that cannot
// be written) is one answer: 503 with Retry-After; the cause (which names files) is logged.
void send_storage_unavailable(Context& ctx, httplib::Response& res, const std::exception& e) {
  ctx.log({{"level", "error"},
           {"event", "storage_unavailable"},
           {"request_id", request_state().request_id},
           {"error", e.what()}});
  auto p = make_problem(503, "storage-unavailable", "Storage is unavailable",
                        "the request was not stored; retry later");
  p.retry_after_s = ctx.config.retry_after_s;
  send_problem(res, p);
}

}  // namespace

void add_route(httplib::Server& http, Context& ctx, Method method, const std::string& pattern,
               const std::string& route, Handler handler) {
  // The one list of routes: 405 + Allow and OPTIONS read the methods of a path from it.
  ctx.routes.add(pattern, route, method == Method::kGet ? "GET" : "POST");
  auto wrapped = [&ctx, route, handler = std::move(handler)](const httplib::Request& req,
                                                             httplib::Response& res) {
    request_state().route = route;
    try {
      // The one body gate: no handler parses or copies a body that exceeds the JSON limits.
      if (!req.body.empty()) {
        if (auto p = check_json_body(req.body, ctx.config.limits)) {
          send_problem(res, *p);
          return;
        }
      }
      handler(req, res);
    } catch (const HttpError& e) {
      send_problem(res, e.problem());
    } catch (const engine::InputError& e) {
      send_problem(res, problem_from_input_error(e));
    } catch (const storage::StorageError& e) {
      send_storage_unavailable(ctx, res, e);
    } catch (const std::filesystem::filesystem_error& e) {
      // The files a handler touches are the server's own (stored files, the map cache): one
      // that cannot be created or read is storage failing, not the request.
      send_storage_unavailable(ctx, res, e);
    } catch (const nlohmann::json::exception& e) {
      // A member of an unexpected JSON type read without a check: the client's input, but the
      // library's text is not an answer (it may quote the body), so it is logged.
      ctx.log(
          {{"level", "error"}, {"request_id", request_state().request_id}, {"error", e.what()}});
      send_problem(
          res, make_problem(400, "malformed-request", "The request body has an unexpected shape",
                            "a member has the wrong JSON type; see the API description"));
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
  } catch (const json::exception&) {
    // out_of_range (a number beyond double's): check_json_body names its path first.
    fail(400, "malformed-json", "The request body is not valid JSON", "a number is out of range");
  }
  if (!body.is_object()) {
    fail(400, "malformed-json", "The request body must be a JSON object",
         "got a JSON " + std::string(body.type_name()));
  }
  return body;
}

std::int64_t query_int(const httplib::Request& req, const std::string& name, std::int64_t fallback,
                       std::int64_t lo, std::int64_t hi) {
  if (!req.has_param(name)) return fallback;
  const auto text = req.get_param_value(name);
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
  return req.has_param(name) ? req.get_param_value(name) : std::string();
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
