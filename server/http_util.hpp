#pragma once
// Small helpers every route file uses: registering a handler under its route pattern with the
// catch-all that turns every exception into a problem document (no user input may produce a
// 500), reading a JSON body, answering JSON, query parameters, ids and timestamps.
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "server/context.hpp"
#include "server/problem.hpp"

namespace pitwall::server {

using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;

// Per-request state kept on the connection's thread between the pre-routing handler, the
// route handler and the logger (httplib runs all three on one thread).
struct RequestState {
  std::string route = "unmatched";  // the matched pattern, e.g. "/v1/plans/{id}"
  std::string request_id;
  std::chrono::steady_clock::time_point started;
  // The request's byte ranges, taken off the request by the pre-routing handler so that
  // httplib applies none to API and error answers; only send_static honours them.
  httplib::Ranges ranges;
};
RequestState& request_state();

enum class Method { kGet, kPost };
// `pattern` is the httplib regex, `route` its label in metrics and logs.
void add_route(httplib::Server& http, Context& ctx, Method method, const std::string& pattern,
               const std::string& route, Handler handler);

void send_json(httplib::Response& res, int status, const nlohmann::json& body);
// The bytes send_json sends for `body`, and sending such bytes as they are (a cached answer).
std::string json_text(const nlohmann::json& body);
void send_json_text(httplib::Response& res, int status, const std::string& text);
void send_problem(httplib::Response& res, const Problem& problem);
// A static file's bytes (openapi.yaml, the dashboard): 200, or 206 with Content-Range for one
// satisfiable byte range; more than one range, or one past the end, is 416 problem+json (a
// multipart answer of many overlapping ranges would be a client-chosen amplification). The body
// is taken by reference: httplib 0.11.4 copies it into the response whatever it is given.
void send_static(httplib::Response& res, const std::string& body, const std::string& type);
// Makes the answer already in `res` end its connection once it is written: httplib 0.11.4
// keeps a connection open unless the request asked otherwise or a write fails, so the body is
// sent by a content provider that writes it all and then reports failure. For refusals whose
// body was never read: its bytes must not be taken for the next request.
void close_after_answer(const httplib::Request& req, httplib::Response& res);

// The body as a JSON object: 400 malformed-json (with the parser's position) otherwise.
nlohmann::json json_body(const httplib::Request& req);

// ?name=N within [lo, hi]; 400 naming the parameter otherwise.
std::int64_t query_int(const httplib::Request& req, const std::string& name, std::int64_t fallback,
                       std::int64_t lo, std::int64_t hi);
std::string query_text(const httplib::Request& req, const std::string& name);

std::string random_id();  // 32 hex digits from the OS's random source

[[noreturn]] void not_found(const std::string& what, const std::string& id);

}  // namespace pitwall::server
