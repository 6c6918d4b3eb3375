#include "server/http_util.hpp"

#include <sys/stat.h>

#include <ctime>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>

#include "api/content_hash.hpp"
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

// An entity tag's opaque part with its quotes, without a weak prefix ("W/").
std::string strong_part(const std::string& tag) {
  return tag.rfind("W/", 0) == 0 ? tag.substr(2) : tag;
}

// Whether an If-None-Match value (#entity-tag or "*") names `etag`, compared weakly.
bool names_tag(const std::string& value, const std::string& etag) {
  const auto want = strong_part(etag);
  std::size_t i = 0;
  while (i < value.size()) {
    const char c = value[i];
    if (c == ' ' || c == '\t' || c == ',') {
      ++i;
      continue;
    }
    if (c == '*') return true;
    std::size_t start = i;
    if (value.compare(i, 2, "W/") == 0) i += 2;
    if (i >= value.size() || value[i] != '"') return false;  // not a list of entity tags
    const auto close = value.find('"', i + 1);
    if (close == std::string::npos) return false;
    if (strong_part(value.substr(start, close + 1 - start)) == want) return true;
    i = close + 1;
  }
  return false;
}

}  // namespace

bool answer_not_modified(const httplib::Request& req, httplib::Response& res,
                         const std::string& etag) {
  res.set_header("ETag", etag);
  const auto count = req.get_header_value_count("If-None-Match");
  for (std::size_t n = 0; n < count; ++n) {
    if (names_tag(req.get_header_value("If-None-Match", n), etag)) {
      res.status = 304;
      res.body.clear();
      return true;
    }
  }
  return false;
}

bool immutable_kind(const std::string& kind) {
  return kind == "lap" || kind == "map" || kind == "plan" || kind == "sweep" || kind == "car_fit" ||
         kind == "race_direct" || kind == "track" || kind == "car" || kind == "regulations";
}

void send_object_text(const httplib::Request& req, httplib::Response& res, const std::string& text,
                      bool immutable) {
  res.set_header("Cache-Control", immutable ? "public, max-age=31536000, immutable" : "no-cache");
  if (answer_not_modified(req, res, '"' + api::sha256_hex(text).substr(0, 32) + '"')) return;
  send_json_text(res, 200, text);
}

namespace {

std::string hex_of(const std::string& bytes) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (const unsigned char c : bytes) {
    out += kHex[c >> 4];
    out += kHex[c & 0xf];
  }
  return out;
}

[[noreturn]] void bad_query(const std::string& name, const std::string& message,
                            const std::string& limit) {
  Problem p = make_problem(400, "invalid-field", "Invalid query parameter",
                           "query parameter " + name + " " + message);
  p.errors =
      json::array({{{"path", ""}, {"field", "?" + name}, {"message", message}, {"limit", limit}}});
  throw HttpError(p);
}

std::string percent_encoded(const std::string& text) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (const unsigned char c : text) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    }
  }
  return out;
}

}  // namespace

Page query_page(const httplib::Request& req, std::int64_t default_limit) {
  Page page;
  page.limit = query_int(req, "limit", default_limit, 1, 1000);
  page.offset = query_int(req, "offset", 0, 0, 1'000'000'000);
  if (!req.has_param("cursor")) return page;
  if (req.has_param("offset")) bad_query("offset", "cannot be combined with cursor", "no offset");
  // A cursor is the hex of "<created_at>\n<id>", as next_link writes it.
  const auto text = req.get_param_value("cursor");
  std::string bytes;
  bool ok = !text.empty() && text.size() <= 512 && text.size() % 2 == 0;
  for (std::size_t i = 0; ok && i < text.size(); i += 2) {
    const auto digit = [](char c) {
      return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
    };
    const int hi = digit(text[i]), lo = digit(text[i + 1]);
    ok = hi >= 0 && lo >= 0;
    bytes += static_cast<char>(hi * 16 + lo);
  }
  const auto cut = ok ? bytes.find('\n') : std::string::npos;
  if (cut == std::string::npos || cut == 0 || cut + 1 == bytes.size()) {
    bad_query("cursor", "is not a cursor this server gave", "the next link of a page");
  }
  page.after = storage::ListCursor{bytes.substr(0, cut), bytes.substr(cut + 1)};
  return page;
}

json next_link(const httplib::Request& req, const std::string& path,
               const std::vector<std::string>& keep, const Page& page, bool more,
               const storage::ListCursor& last) {
  if (!more) return nullptr;
  std::string link = path + "?";
  for (const auto& name : keep) {
    if (req.has_param(name)) link += name + "=" + percent_encoded(req.get_param_value(name)) + "&";
  }
  return link + "limit=" + std::to_string(page.limit) +
         "&cursor=" + hex_of(last.created_at + "\n" + last.id);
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

namespace {

[[noreturn]] void bad_idempotency_key(int status, const std::string& slug, const std::string& title,
                                      const std::string& message, const std::string& limit) {
  Problem p = make_problem(status, slug, title, "Idempotency-Key " + message);
  p.errors = json::array(
      {{{"path", ""}, {"field", "Idempotency-Key"}, {"message", message}, {"limit", limit}}});
  if (status == 409) p.retry_after_s = 1;
  throw HttpError(p);
}

// Runs `handler` under the request's Idempotency-Key (Creates::kYes, http_util.hpp): the first
// 2xx answer is kept and replayed; a request that stores nothing frees the key.
void run_idempotent(Context& ctx, const std::string& route, const Handler& handler,
                    const httplib::Request& req, httplib::Response& res) {
  if (req.get_header_value_count("Idempotency-Key") > 1) {
    bad_idempotency_key(400, "invalid-field", "Invalid header", "is given more than once", "one");
  }
  const auto key = req.get_header_value("Idempotency-Key");
  constexpr const char* kKeyLimit = "1-255 characters of [A-Za-z0-9._:-]";
  const bool plain =
      !key.empty() && key.size() <= 255 && std::all_of(key.begin(), key.end(), [](unsigned char c) {
        return std::isalnum(c) || c == '.' || c == '_' || c == ':' || c == '-';
      });
  if (!plain)
    bad_idempotency_key(400, "invalid-field", "Invalid header", "is malformed", kKeyLimit);
  const auto claim = ctx.store.claim_idempotency_key(route, key, api::sha256_hex(req.body),
                                                     kIdempotencyKeyExpiryS);
  switch (claim.outcome) {
    case storage::IdempotencyClaim::kReplay:
      if (!claim.location.empty()) res.set_header("Location", claim.location);
      res.set_header("Idempotent-Replayed", "true");
      send_json_text(res, claim.status, claim.response);
      return;
    case storage::IdempotencyClaim::kInProgress:
      bad_idempotency_key(409, "conflict", "A request with this key is being answered",
                          "names a request still being answered; retry later", "one at a time");
    case storage::IdempotencyClaim::kOtherBody:
      bad_idempotency_key(422, "idempotency-key-reused", "The key was used for another request",
                          "was sent before with another body", "one body per key");
    case storage::IdempotencyClaim::kClaimed:
      break;
  }
  try {
    handler(req, res);
  } catch (...) {
    ctx.store.release_idempotency_key(route, key);
    throw;
  }
  if (res.status >= 200 && res.status < 300 && !res.content_provider_) {
    ctx.store.complete_idempotency_key(route, key, res.status, res.get_header_value("Location"),
                                       res.body);
  } else {
    ctx.store.release_idempotency_key(route, key);
  }
}

}  // namespace

void add_route(httplib::Server& http, Context& ctx, Method method, const std::string& pattern,
               const std::string& route, Handler handler, Creates creates) {
  // The one list of routes: 405 + Allow and OPTIONS read the methods of a path from it.
  ctx.routes.add(pattern, route,
                 method == Method::kGet    ? "GET"
                 : method == Method::kPost ? "POST"
                                           : "DELETE");
  auto wrapped = [&ctx, route, creates, handler = std::move(handler)](const httplib::Request& req,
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
      if (creates == Creates::kYes && req.has_header("Idempotency-Key")) {
        run_idempotent(ctx, route, handler, req, res);
      } else {
        handler(req, res);
      }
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
  } else if (method == Method::kPost) {
    http.Post(pattern, wrapped);
  } else {
    http.Delete(pattern, wrapped);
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

void send_object_page(Context& ctx, const httplib::Request& req, httplib::Response& res,
                      const std::string& kind, const std::string& base, json first,
                      const std::function<void(json&)>& decorate) {
  const auto page = query_page(req, 50);
  // One more than asked for tells whether a next page exists.
  auto rows = ctx.store.list_objects(kind, page.limit + 1, page.offset, page.after);
  const bool more = static_cast<std::int64_t>(rows.size()) > page.limit;
  if (more) rows.pop_back();
  json items = page.after || page.offset > 0 ? json::array() : std::move(first);
  for (const auto& o : rows) {
    auto v = object_json(o);
    v.erase("result");
    v["builtin"] = false;
    v["url"] = base + "/" + o.id;
    if (decorate) decorate(v);
    items.push_back(v);
  }
  const auto last = rows.empty() ? storage::ListCursor{}
                                 : storage::ListCursor{rows.back().created_at, rows.back().id};
  send_json(res, 200,
            {{"items", items},
             {"limit", page.limit},
             {"offset", page.offset},
             {"next", next_link(req, base, {}, page, more, last)}});
}

void delete_stored_object(Context& ctx, httplib::Response& res, const std::string& kind,
                          const std::string& id, const std::string& what) {
  switch (ctx.store.delete_object(kind, id)) {
    case storage::DeleteOutcome::kNotFound:
      not_found(what, id);
    case storage::DeleteOutcome::kJobRunning:
      fail(409, "conflict", "A job computes the object",
           "a queued or running job computes this " + what +
               "; cancel the job (POST /v1/jobs/{id}/cancel) first");
    case storage::DeleteOutcome::kDeleted:
      res.status = 204;
      return;
  }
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

std::string file_time_text(const std::filesystem::path& path) {
  struct stat st {};
  std::time_t t = 0;
  if (::stat(path.c_str(), &st) == 0) t = st.st_mtime;
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

void not_found(const std::string& what, const std::string& id) {
  // The id is echoed only when it is one of ours in form (hex), never arbitrary input.
  bool hex = !id.empty() && id.size() <= 64;
  for (const char c : id) hex = hex && std::isxdigit(static_cast<unsigned char>(c));
  fail(404, "not-found", "Not found", "no " + what + (hex ? " with id " + id : " with that id"));
}

}  // namespace pitwall::server
