#pragma once
// Who may talk to the service and how, applied in the pre-routing handler before the request
// limits (docs/service.md, "Access"):
// - The Host allowlist, against DNS rebinding: a page of another site whose name was made to
//   resolve to this server's address reaches it with that site's name in Host, so only the
//   names the server is known by are answered (421 host-not-allowed otherwise; HTTP/1.1
//   without exactly one Host, or a Host that is not a host[:port], is 400).
// - CORS: no cross-origin access unless origins are named; a named origin's requests carry
//   Access-Control-Allow-Origin, and a write or OPTIONS from any other foreign origin is 403
//   origin-not-allowed (a browser sends a form's or script's cross-site POST without asking
//   first, so refusing it here is what keeps another site from writing).
// - The route table: every path pattern and its methods, recorded by add_route as routes are
//   registered (the one list of routes), for 405 with Allow and for OPTIONS.
// No header value is echoed into an answer except an allowed Origin (it equals a configured
// one).
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "server/config.hpp"
#include "server/problem.hpp"

namespace httplib {
struct Request;
struct Response;
}  // namespace httplib

namespace pitwall::server {

// Filled while the server starts (add_route), only read once it serves: no lock.
class RouteTable {
 public:
  // `pattern`: the httplib regex; `route`: its label ("/v1/plans/{id}"); `method`: GET, POST.
  void add(const std::string& pattern, const std::string& route, const std::string& method);

  struct Match {
    std::string route;
    std::vector<std::string> methods;  // as registered; GET also answers HEAD
  };
  // The routes whose patterns match the whole path, as httplib matches them: the first one's
  // label, the methods of all.
  std::optional<Match> find(const std::string& path) const;

 private:
  struct Entry {
    std::string pattern;
    std::regex regex;
    Match match;
  };
  std::vector<Entry> entries_;
};

// The methods a route answers, as the Allow header lists them: "GET, HEAD, POST, OPTIONS".
std::string allow_header(const RouteTable::Match& match);

struct AccessPolicy {
  bool any_host = false;
  std::vector<std::string> hosts;    // lowercase, without port, IPv6 literals in brackets
  std::vector<std::string> origins;  // lowercase scheme://host[:port]
};
// The policy of a configuration (its defaults follow config.host). Throws engine::InputError
// naming --allowed-host or --cors-origin for a value that is not a host name or an origin.
AccessPolicy access_policy(const ServerConfig& config);

// The Host and Origin checks. Sets Vary (when origins are configured) and, for an allowed
// origin, Access-Control-Allow-Origin and -Expose-Headers on `res`, so that refusals carry
// them too. A problem means: refuse, and close the connection.
std::optional<Problem> check_access(const httplib::Request& req, httplib::Response& res,
                                    const AccessPolicy& policy);

// OPTIONS on a known path: 204 with Allow and, for a preflight of an allowed origin,
// Access-Control-Allow-Methods, -Allow-Headers and -Max-Age; 404 on another path. Runs no
// route handler, so it needs no token and changes nothing.
void answer_options(const httplib::Request& req, httplib::Response& res, const AccessPolicy& policy,
                    const RouteTable& routes);

// For a request httplib found no handler for: 405 with Allow when its path is a route's (the
// method is not one of the route's), answered in `res`; false (nothing done) otherwise.
bool answer_method_not_allowed(const httplib::Request& req, httplib::Response& res,
                               const RouteTable& routes);

}  // namespace pitwall::server
