#include "server/request_policy.hpp"

#include <algorithm>
#include <cctype>

#include "engine/model/error.hpp"
#include "server/http_util.hpp"

namespace pitwall::server {
namespace {

using nlohmann::json;

// The headers a page of an allowed origin may read from an answer (beyond the CORS-safelisted
// ones): the request id to quote, where a created object is, when to retry, whether it came
// from the cache, why a write was refused and what part of a file was sent.
constexpr const char* kExposedHeaders =
    "X-Request-Id, Location, Retry-After, X-Pitwall-Cache, WWW-Authenticate, Content-Range, "
    "Content-Disposition, ETag, Idempotent-Replayed";
// The request headers a page may send: the token, a JSON body's type, its own request id, a
// retry's idempotency key and a revalidation's entity tags.
constexpr const char* kAllowedRequestHeaders =
    "Authorization, Content-Type, X-Request-Id, Idempotency-Key, If-None-Match";
// How long a browser may keep a preflight's answer (Chromium keeps at most 2 h).
constexpr const char* kPreflightMaxAgeS = "600";

const std::vector<std::string> kLoopbackHosts = {"localhost", "127.0.0.1", "[::1]"};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool contains(const std::vector<std::string>& list, const std::string& s) {
  return std::find(list.begin(), list.end(), s) != list.end();
}

// The host of "host[:port]" (a Host header's value or the authority of an origin), lowercase
// and without the port; nullopt when it is not one: a name of [a-z0-9._-] or an IPv6 literal
// in brackets, and a port of digits.
std::optional<std::string> host_of(const std::string& authority) {
  const auto v = lower(authority);
  std::string host, rest;
  if (!v.empty() && v.front() == '[') {
    const auto close = v.find(']');
    if (close == std::string::npos) return std::nullopt;
    host = v.substr(0, close + 1);
    rest = v.substr(close + 1);
    const auto inner = host.substr(1, host.size() - 2);
    if (inner.empty() || inner.find_first_not_of("0123456789abcdef:.") != std::string::npos)
      return std::nullopt;
  } else {
    const auto colon = v.find(':');
    host = v.substr(0, colon);
    rest = colon == std::string::npos ? "" : v.substr(colon);
    if (host.empty() ||
        host.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789.-_") != std::string::npos)
      return std::nullopt;
  }
  if (!rest.empty() && (rest.front() != ':' || rest.size() > 6 ||
                        rest.find_first_not_of("0123456789", 1) != std::string::npos))
    return std::nullopt;
  return host;
}

// A configured host name as Host headers carry it: an IPv6 address in brackets.
std::optional<std::string> configured_host(const std::string& name) {
  const bool ipv6 = std::count(name.begin(), name.end(), ':') > 1 && name.front() != '[';
  auto host = host_of(ipv6 ? "[" + name + "]" : name);
  // A port in the name would be ignored, as in the header: refused so that nobody expects it
  // to count.
  if (!host || (!ipv6 && *host != lower(name))) return std::nullopt;
  return host;
}

bool wildcard_bind(const std::string& host) {
  return host.empty() || host == "0.0.0.0" || host == "::" || host == "[::]" || host == "*";
}

Problem host_problem(int status, const std::string& slug, const std::string& title,
                     const std::string& detail, const std::string& message,
                     const std::string& limit) {
  auto p = make_problem(status, slug, title, detail);
  p.errors =
      json::array({{{"path", ""}, {"field", "Host"}, {"message", message}, {"limit", limit}}});
  return p;
}

}  // namespace

void RouteTable::add(const std::string& pattern, const std::string& route,
                     const std::string& method) {
  for (auto& e : entries_) {
    if (e.pattern != pattern) continue;
    if (!contains(e.match.methods, method)) e.match.methods.push_back(method);
    return;
  }
  entries_.push_back({pattern, std::regex(pattern), {route, {method}}});
}

std::optional<RouteTable::Match> RouteTable::find(const std::string& path) const {
  // httplib looks a method's handlers up on their own, so a path two patterns match (the
  // car "fits" and a car's id) has the methods of both; its label is the first one's.
  std::optional<Match> found;
  for (const auto& e : entries_) {
    if (!std::regex_match(path, e.regex)) continue;
    if (!found) {
      found = e.match;
      continue;
    }
    for (const auto& m : e.match.methods)
      if (!contains(found->methods, m)) found->methods.push_back(m);
  }
  return found;
}

std::string allow_header(const RouteTable::Match& match) {
  std::string out;
  for (const char* m : {"GET", "HEAD", "POST", "DELETE"}) {
    const bool has =
        contains(match.methods, m) || (m == std::string("HEAD") && contains(match.methods, "GET"));
    if (has) out += std::string(m) + ", ";
  }
  return out + "OPTIONS";
}

AccessPolicy access_policy(const ServerConfig& config) {
  AccessPolicy p;
  for (const auto& name : config.allowed_hosts) {
    if (name == "*") {
      p.any_host = true;
      continue;
    }
    const auto host = configured_host(name);
    if (!host) {
      throw engine::InputError("--allowed-host", "is not a host name",
                               "a name of [a-z0-9._-] or an IP address, without a port; * for any");
    }
    if (!contains(p.hosts, *host)) p.hosts.push_back(*host);
  }
  // Unconfigured, a wildcard bind answers every name it may be reached by; a specific one
  // (and any configured list) answers its own address and the loopback names, which a page
  // of another site cannot make a browser send.
  if (config.allowed_hosts.empty() && wildcard_bind(config.host)) p.any_host = true;
  for (const auto& h : kLoopbackHosts) {
    if (!contains(p.hosts, h)) p.hosts.push_back(h);
  }
  if (!wildcard_bind(config.host)) {
    if (const auto bound = configured_host(config.host); bound && !contains(p.hosts, *bound))
      p.hosts.push_back(*bound);
  }
  for (const auto& origin : config.cors_origins) {
    const auto o = lower(origin);
    const auto scheme_end = o.find("://");
    const auto scheme = o.substr(0, scheme_end);
    const bool ok = scheme_end != std::string::npos && (scheme == "http" || scheme == "https") &&
                    host_of(o.substr(scheme_end + 3)).has_value();
    if (!ok) {
      throw engine::InputError("--cors-origin", "is not an origin",
                               "scheme://host[:port] (http or https, no path, no *)");
    }
    if (!contains(p.origins, o)) p.origins.push_back(o);
  }
  return p;
}

std::optional<Problem> check_access(const httplib::Request& req, httplib::Response& res,
                                    const AccessPolicy& policy) {
  const auto hosts = req.get_header_value_count("Host");
  const auto host_header = req.get_header_value("Host");
  if (hosts > 1 || (hosts == 0 && req.version == "HTTP/1.1")) {
    return host_problem(400, "malformed-request", "Malformed request",
                        "an HTTP/1.1 request needs exactly one Host header",
                        hosts > 1 ? "is given more than once" : "is missing", "exactly one");
  }
  if (hosts == 1) {
    const auto host = host_of(host_header);
    if (!host) {
      return host_problem(400, "malformed-request", "Malformed request",
                          "the Host header is not a host name with an optional port",
                          "is not host[:port]", "host[:port]");
    }
    if (!policy.any_host && !contains(policy.hosts, *host)) {
      // The value is not repeated: it is the client's, and it may be long.
      return host_problem(421, "host-not-allowed", "Host not allowed",
                          "the Host header names a host this server does not answer for "
                          "(pitwall serve --allowed-host names more)",
                          "is not an allowed host", "a host the server was started to answer");
    }
  }

  if (!policy.origins.empty()) res.set_header("Vary", "Origin");
  if (!req.has_header("Origin")) return std::nullopt;
  const auto origin = req.get_header_value("Origin");
  const auto o = lower(origin);
  if (contains(policy.origins, o)) {
    res.set_header("Access-Control-Allow-Origin", origin);
    res.set_header("Access-Control-Expose-Headers", kExposedHeaders);
    return std::nullopt;
  }
  // The server's own pages (the dashboard) send their origin with every write.
  const auto own = lower(host_header);
  if (hosts == 1 && (o == "http://" + own || o == "https://" + own)) return std::nullopt;
  // A foreign page may read nothing (no Allow-Origin), and may change nothing: a cross-site
  // POST without a preflight (a form, or a fetch without a body) would otherwise run.
  if (req.method == "GET" || req.method == "HEAD") return std::nullopt;
  auto p = make_problem(403, "origin-not-allowed", "Origin not allowed",
                        "cross-origin requests are answered only for the origins the server "
                        "was started with (pitwall serve --cors-origin)");
  p.errors = json::array({{{"path", ""},
                           {"field", "Origin"},
                           {"message", "is not an allowed origin"},
                           {"limit", "an origin the server was started with"}}});
  return p;
}

void answer_options(const httplib::Request& req, httplib::Response& res, const AccessPolicy& policy,
                    const RouteTable& routes) {
  const auto match = routes.find(req.path);
  if (!match) {
    send_problem(res, make_problem(404, "not-found", "Not found", "no such endpoint"));
    return;
  }
  request_state().route = match->route;
  res.status = 204;
  res.set_header("Allow", allow_header(*match));
  const bool allowed_origin =
      req.has_header("Origin") && contains(policy.origins, lower(req.get_header_value("Origin")));
  if (allowed_origin && req.has_header("Access-Control-Request-Method")) {
    const auto allow = allow_header(*match);
    res.set_header("Access-Control-Allow-Methods", allow.substr(0, allow.rfind(", OPTIONS")));
    res.set_header("Access-Control-Allow-Headers", kAllowedRequestHeaders);
    res.set_header("Access-Control-Max-Age", kPreflightMaxAgeS);
  }
}

bool answer_method_not_allowed(const httplib::Request& req, httplib::Response& res,
                               const RouteTable& routes) {
  if (res.status != 404) return false;
  const auto match = routes.find(req.path);
  if (!match) return false;
  // A method the path has: the 404 is its handler's own (no such object, no such file).
  const std::string method = req.method == "HEAD" ? "GET" : req.method;
  if (contains(match->methods, method)) return false;
  request_state().route = match->route;
  const auto allow = allow_header(*match);
  res.set_header("Allow", allow);
  // The method is one of httplib's own few names (it refuses others), so it may be repeated.
  send_problem(res,
               make_problem(405, "method-not-allowed", "Method not allowed",
                            req.method + " is not a method of this endpoint; it answers " + allow));
  return true;
}

}  // namespace pitwall::server
