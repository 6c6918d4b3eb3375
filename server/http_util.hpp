#pragma once
// Small helpers every route file uses: registering a handler under its route pattern with the
// catch-all that turns every exception into a problem document (no user input may produce a
// 500), reading a JSON body, answering JSON, query parameters, ids and timestamps.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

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

enum class Method { kGet, kPost, kDelete };
// Whether a POST creates a stored object, and so takes an Idempotency-Key: a retry with the
// same key and the same body bytes is answered the first answer (status, Location, body;
// `Idempotent-Replayed: true`) without running the handler; the same key with another body is
// 422, while the first is still being answered 409. Keys are 1-255 characters of
// [A-Za-z0-9._:-] (400 naming the header), kept per route for kIdempotencyKeyExpiryS.
enum class Creates { kNo, kYes };
inline constexpr std::int64_t kIdempotencyKeyExpiryS = 24 * 3600;
// `pattern` is the httplib regex, `route` its label in metrics and logs.
void add_route(httplib::Server& http, Context& ctx, Method method, const std::string& pattern,
               const std::string& route, Handler handler, Creates creates = Creates::kNo);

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

// Conditional GET (RFC 9110 §13.1.2): sets `etag` (a quoted entity tag) on the answer and
// answers 304 without a body, returning true, when the request's If-None-Match (every such
// header, a comma-separated list, "*" for any) names it, compared weakly (W/"x" matches "x").
bool answer_not_modified(const httplib::Request& req, httplib::Response& res,
                         const std::string& etag);
// A stored object's answer with its ETag (a hash of the bytes) and 304 on a match. `immutable`:
// a content-addressed object that is ready (its id is the hash of its inputs and it never
// changes), `Cache-Control: public, max-age=31536000, immutable`; else `no-cache` (revalidate).
void send_object_text(const httplib::Request& req, httplib::Response& res, const std::string& text,
                      bool immutable);
// Whether a stored object of this kind is content-addressed and, when ready, never changes.
bool immutable_kind(const std::string& kind);

// Cursor pagination of the listings: ?cursor= (opaque: the position after a page's last item)
// and ?limit=; ?offset= still works but is deprecated, and not with a cursor (400).
struct Page {
  std::int64_t limit = 50;
  std::int64_t offset = 0;
  std::optional<storage::ListCursor> after;
};
Page query_page(const httplib::Request& req, std::int64_t default_limit);
// The `next` link: `path` with the request's parameters named in `keep` (filters), `limit` and
// the cursor after `last`; null when `more` is false (the last page).
nlohmann::json next_link(const httplib::Request& req, const std::string& path,
                         const std::vector<std::string>& keep, const Page& page, bool more,
                         const storage::ListCursor& last);

// The body as a JSON object: 400 malformed-json (with the parser's position) otherwise.
nlohmann::json json_body(const httplib::Request& req);

// ?name=N within [lo, hi]; 400 naming the parameter otherwise.
std::int64_t query_int(const httplib::Request& req, const std::string& name, std::int64_t fallback,
                       std::int64_t lo, std::int64_t hi);
std::string query_text(const httplib::Request& req, const std::string& name);

// A listing page of stored objects of `kind` (their envelopes without `result`, with `url` and
// `builtin: false`): {items, limit, offset, next}. `first` is put before the stored ones on the
// first page (built-ins), not counted in `limit`; `decorate` changes each stored one's entry.
void send_object_page(Context& ctx, const httplib::Request& req, httplib::Response& res,
                      const std::string& kind, const std::string& base,
                      nlohmann::json first = nlohmann::json::array(),
                      const std::function<void(nlohmann::json&)>& decorate = {});

// DELETE of a stored object: 204; 404 when there is none; 409 while a queued or running job
// computes it (cancel the job first: nothing is removed).
void delete_stored_object(Context& ctx, httplib::Response& res, const std::string& kind,
                          const std::string& id, const std::string& what);

std::string random_id();
// A file's modification time, RFC 3339 (a built-in's created_at and updated_at).
std::string file_time_text(
    const std::filesystem::path& path);  // 32 hex digits from the OS's random source

[[noreturn]] void not_found(const std::string& what, const std::string& id);

}  // namespace pitwall::server
