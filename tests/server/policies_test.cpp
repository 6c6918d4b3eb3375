// The service's access and storage policies: the Host allowlist (DNS rebinding), 405 with
// Allow from the one route table, CORS (none by default, named origins exactly), readiness that
// notices storage it cannot write, 503 storage-unavailable on every write route when the
// database or the stored files' folder refuses, and stored names and files (one name rule,
// compact files, a size limit checked before writing, no temporary file left behind). No
// answer carries a server path.
// First: it includes Eigen before httplib.h (see there).
#include "tests/server/server_support.hpp"

#include <algorithm>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "engine/model/error.hpp"
#include "server/objects.hpp"
#include "server/request_policy.hpp"
#include "storage/database.hpp"

namespace pitwall::server_test {
namespace {

std::string get_request(const std::string& path, const std::string& host_lines) {
  return "GET " + path + " HTTP/1.1\r\n" + host_lines + "Connection: close\r\n\r\n";
}

std::string body_of(const std::string& raw) {
  const auto at = raw.find("\r\n\r\n");
  return at == std::string::npos ? "" : raw.substr(at + 4);
}

std::string slug_of(const std::string& body) {
  const auto doc = json::parse(body, nullptr, false);
  if (!doc.is_object()) return "";
  const std::string type = doc.value("type", "");
  return type.substr(type.rfind('/') + 1);
}

std::string slug_of(const httplib::Result& r) {
  return r ? slug_of(r->body) : "";
}

// The answer names none of the server's folders (its database's, the data, the source tree).
void expect_no_path(const std::string& body, const TestServer& s) {
  for (const auto& path : {s.dir.string(), std::string(PITWALL_SOURCE_DIR),
                           fs::temp_directory_path().string() + "/"}) {
    EXPECT_EQ(body.find(path), std::string::npos) << "names " << path << ": " << body;
  }
}

json oval_segments(const std::string& name) {
  const double arc = 3.141592653589793 * 80.0;
  return {{"name", name},
          {"segments",
           {{{"kind", "straight"}, {"length_m", 400.0}},
            {{"kind", "arc"}, {"length_m", arc}, {"radius_m", 80.0}, {"turn", "left"}},
            {{"kind", "straight"}, {"length_m", 400.0}},
            {{"kind", "arc"}, {"length_m", arc}, {"radius_m", 80.0}, {"turn", "left"}}}}};
}

json track_body(const std::string& name) {
  return {{"name", name}, {"segments", oval_segments(name)}};
}

// A built-in car or regulation set's document under another name: a new stored object.
json builtin_document(TestServer& s, const std::string& plural, const std::string& name,
                      const std::string& new_name) {
  auto c = s.client();
  auto doc = body_json(c.Get(("/v1/" + plural + "/" + name).c_str()))["result"]["document"];
  doc["name"] = new_name;
  return doc;
}

std::vector<fs::path> files_under(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.is_regular_file()) out.push_back(e.path());
  return out;
}

// ---------------------------------------------------------------------------------------------
// The policy of a configuration.

TEST(AccessPolicy, DefaultsFollowTheBindAddress) {
  server::ServerConfig c;
  auto p = server::access_policy(c);  // 127.0.0.1
  EXPECT_FALSE(p.any_host);
  EXPECT_EQ(p.hosts, (std::vector<std::string>{"localhost", "127.0.0.1", "[::1]"}));
  c.host = "127.0.0.2";
  EXPECT_EQ(server::access_policy(c).hosts.back(), "127.0.0.2");
  c.host = "::1";
  EXPECT_EQ(server::access_policy(c).hosts.size(), 3u);  // [::1] is a loopback name already
  c.host = "10.1.2.3";
  p = server::access_policy(c);
  EXPECT_FALSE(p.any_host);
  EXPECT_EQ(p.hosts, (std::vector<std::string>{"localhost", "127.0.0.1", "[::1]", "10.1.2.3"}));
  for (const std::string wildcard : {"0.0.0.0", "::"}) {
    c.host = wildcard;
    EXPECT_TRUE(server::access_policy(c).any_host) << wildcard;
    // Named hosts make a wildcard bind check too.
    c.allowed_hosts = {"Pit.Example", "fd00::1"};
    p = server::access_policy(c);
    EXPECT_FALSE(p.any_host) << wildcard;
    EXPECT_EQ(p.hosts, (std::vector<std::string>{"pit.example", "[fd00::1]", "localhost",
                                                 "127.0.0.1", "[::1]"}));
    c.allowed_hosts = {"pit.example", "*"};
    EXPECT_TRUE(server::access_policy(c).any_host);
    c.allowed_hosts.clear();
  }
}

TEST(AccessPolicy, BadNamesAndOriginsAreRefusedNamingTheFlag) {
  for (const std::string bad : {"pit.example:8080", "a b", "", "pit/example", "[::1"}) {
    server::ServerConfig c;
    c.allowed_hosts = {bad};
    try {
      server::access_policy(c);
      ADD_FAILURE() << "accepted host " << bad;
    } catch (const engine::InputError& e) {
      EXPECT_EQ(e.problems().front().field, "--allowed-host") << bad;
    }
  }
  for (const std::string bad :
       {"*", "null", "pit.example", "https://pit.example/", "ftp://pit.example", "https://"}) {
    server::ServerConfig c;
    c.cors_origins = {bad};
    try {
      server::access_policy(c);
      ADD_FAILURE() << "accepted origin " << bad;
    } catch (const engine::InputError& e) {
      EXPECT_EQ(e.problems().front().field, "--cors-origin") << bad;
    }
  }
  server::ServerConfig c;
  c.cors_origins = {"https://Pit.Example:8443", "http://localhost:3000"};
  EXPECT_EQ(server::access_policy(c).origins,
            (std::vector<std::string>{"https://pit.example:8443", "http://localhost:3000"}));
}

TEST(AccessPolicy, ProblemTextsLoseTheServersPaths) {
  const auto root = fs::temp_directory_path() / "pitwall-policies-root";
  server::add_private_root(root);
  const auto file = (root / "tracks" / "0a1b.csv").string();
  EXPECT_EQ(server::hide_paths_in_text("cannot read " + file + ": line 3"),
            "cannot read 0a1b: line 3");
  EXPECT_EQ(server::hide_paths_in_text("'" + file + "' and '" + file + "'"), "'0a1b' and '0a1b'");
  EXPECT_EQ(server::hide_paths_in_text("no path here"), "no path here");
}

// ---------------------------------------------------------------------------------------------
// Host allowlist.

TEST(HostAllowlist, LoopbackServerAnswersItsOwnNamesOnly) {
  TestServer s("policies_hosts", 1, 2);
  const auto port = std::to_string(s.port);
  for (const auto& host : std::vector<std::string>{"127.0.0.1:" + port, "localhost:" + port,
                                                   "LOCALHOST", "[::1]:" + port, "127.0.0.1"}) {
    const auto r = raw_http(s.port, get_request("/healthz", "Host: " + host + "\r\n"));
    EXPECT_EQ(status_of(r), 200) << host << "\n" << r;
  }
  // A name that resolved to this address: a page of another site (DNS rebinding).
  const std::string long_name(300, 'q');
  for (const auto& host :
       std::vector<std::string>{"evil.example:" + port, "evil.example", long_name,
                                "127.0.0.1.evil.example", "[::2]:" + port}) {
    const auto got = raw_until_close(s.port, get_request("/v1/tracks", "Host: " + host + "\r\n") +
                                                 get_request("/healthz", "Host: localhost\r\n"));
    EXPECT_EQ(status_of(got.bytes), 421) << host << "\n" << got.bytes;
    EXPECT_TRUE(got.closed) << host;
    EXPECT_EQ(got.bytes.find("HTTP/1.1 200"), std::string::npos) << "a second answer";
    EXPECT_NE(got.bytes.find("Connection: close"), std::string::npos) << got.bytes;
    EXPECT_NE(got.bytes.find("application/problem+json"), std::string::npos) << got.bytes;
    const auto body = body_of(got.bytes);
    EXPECT_EQ(slug_of(body), "host-not-allowed") << body;
    EXPECT_EQ(json::parse(body)["errors"][0]["field"], "Host") << body;
    if (host.front() != '[') {
      EXPECT_EQ(body.find(host.substr(0, host.find(':'))), std::string::npos) << "echoed: " << body;
    }
  }
  // HTTP/1.1 needs exactly one Host, of the form host[:port] (RFC 9112 §3.2).
  for (const auto& lines :
       std::vector<std::string>{"", "Host: localhost\r\nHost: localhost\r\n",
                                "Host: user@localhost\r\n", "Host: localhost:80x\r\n"}) {
    const auto got = raw_until_close(s.port, get_request("/healthz", lines));
    EXPECT_EQ(status_of(got.bytes), 400) << lines << "\n" << got.bytes;
    EXPECT_TRUE(got.closed) << lines;
    EXPECT_EQ(slug_of(body_of(got.bytes)), "malformed-request") << got.bytes;
  }
  // HTTP/1.0 predates Host: no name to check (a browser always sends one).
  const auto old = raw_http(s.port, "GET /healthz HTTP/1.0\r\n\r\n");
  EXPECT_EQ(status_of(old), 200) << old;
  // Refusals are counted by their reason.
  auto c = s.client();
  EXPECT_NE(c.Get("/metrics")->body.find("reason=\"host-not-allowed\""), std::string::npos);
}

TEST(HostAllowlist, NamedHostsAndAnyHost) {
  {
    TestServer s("policies_hosts_named", 1, 2, "",
                 [](server::ServerConfig& c) { c.allowed_hosts = {"pit.example"}; });
    EXPECT_EQ(status_of(raw_http(s.port, get_request("/healthz", "Host: pit.example:80\r\n"))),
              200);
    EXPECT_EQ(status_of(raw_http(s.port, get_request("/healthz", "Host: Pit.Example\r\n"))), 200);
    EXPECT_EQ(status_of(raw_http(s.port, get_request("/healthz", "Host: localhost\r\n"))), 200);
    EXPECT_EQ(status_of(raw_http(s.port, get_request("/healthz", "Host: other.example\r\n"))), 421);
  }
  {
    TestServer s("policies_hosts_any", 1, 2, "",
                 [](server::ServerConfig& c) { c.allowed_hosts = {"*"}; });
    EXPECT_EQ(status_of(raw_http(s.port, get_request("/healthz", "Host: any.example\r\n"))), 200);
  }
  {
    // A wildcard bind answers every name unless names are configured.
    TestServer s("policies_hosts_wildcard", 1, 2, "",
                 [](server::ServerConfig& c) { c.host = "0.0.0.0"; });
    EXPECT_EQ(status_of(raw_http(s.port, get_request("/healthz", "Host: 10.0.0.7:8080\r\n"))), 200);
    // Still one Host on HTTP/1.1.
    EXPECT_EQ(status_of(raw_http(s.port, get_request("/healthz", ""))), 400);
  }
}

// ---------------------------------------------------------------------------------------------
// 405 and OPTIONS from the route table.

TEST(Methods, AKnownPathAskedWithAnotherMethodIs405WithAllow) {
  TestServer s("policies_methods", 1, 2);
  auto c = s.client();
  struct Case {
    std::string method, path, allow;
  };
  const std::vector<Case> cases = {
      {"DELETE", "/v1/plans", "GET, HEAD, POST, OPTIONS"},
      {"POST", "/healthz", "GET, HEAD, OPTIONS"},
      {"GET", "/v1/batches", "POST, OPTIONS"},
      {"HEAD", "/v1/batches", "POST, OPTIONS"},
      {"GET", "/v1/maps/0123abcd/eval", "POST, OPTIONS"},
      {"PUT", "/v1/tracks/bahrain", "GET, HEAD, OPTIONS"},
      {"PATCH", "/v1/jobs/0123abcd/cancel", "POST, OPTIONS"},
      {"DELETE", "/v1/mpc/sessions/0123abcd/laps", "GET, HEAD, POST, OPTIONS"},
      {"POST", "/", "GET, HEAD, OPTIONS"},
  };
  for (const auto& k : cases) {
    httplib::Result r = k.method == "DELETE" ? c.Delete(k.path.c_str())
                        : k.method == "POST" ? c.Post(k.path.c_str())
                        : k.method == "GET"  ? c.Get(k.path.c_str())
                        : k.method == "HEAD" ? c.Head(k.path.c_str())
                        : k.method == "PUT"  ? c.Put(k.path.c_str(), "", "application/json")
                                             : c.Patch(k.path.c_str(), "", "application/json");
    ASSERT_TRUE(r) << k.method << " " << k.path;
    EXPECT_EQ(r->status, 405) << k.method << " " << k.path << ": " << r->body;
    EXPECT_EQ(r->get_header_value("Allow"), k.allow) << k.method << " " << k.path;
    if (k.method != "HEAD") {
      EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
      EXPECT_EQ(slug_of(r), "method-not-allowed") << r->body;
    }
  }
  // HEAD where GET exists, unknown paths and unknown ids are as before.
  auto r = c.Head("/v1/tracks");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  r = c.Head("/healthz");
  EXPECT_EQ(r->status, 200);
  r = c.Get("/v1/no-such-thing");
  EXPECT_EQ(r->status, 404);
  EXPECT_EQ(slug_of(r), "not-found");
  r = c.Delete("/v1/no-such-thing");
  EXPECT_EQ(r->status, 404);
  r = c.Get("/v1/plans/0123abcd");
  EXPECT_EQ(r->status, 404);
  EXPECT_FALSE(r->has_header("Allow"));
  // A file the dashboard does not have, asked with the method its path has.
  r = c.Get("/dashboard/.hidden");
  EXPECT_EQ(r->status, 404);
  EXPECT_FALSE(r->has_header("Allow"));
  EXPECT_NE(c.Get("/metrics")->body.find("route=\"/v1/plans\",status=\"405\""), std::string::npos);
}

// OPTIONS lists, for every path of openapi.yaml, exactly the methods the API description gives
// the paths it matches (GET /v1/cars/fits is GET /v1/cars/{id} of the car "fits"): the route
// table and the description agree.
TEST(Methods, OptionsAnswersEveryDescribedPathWithItsMethods) {
  TestServer s("policies_options", 1, 2);
  auto c = s.client();
  std::ifstream in(fs::path(PITWALL_SOURCE_DIR) / "openapi.yaml");
  const std::regex path_line(R"(^  (/[^:]*):\s*$)");
  const std::regex method_line(R"(^    (get|post|put|delete|patch):)");
  std::vector<std::pair<std::string, std::set<std::string>>> paths;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("components:", 0) == 0) break;
    std::smatch m;
    if (std::regex_match(line, m, path_line)) {
      paths.push_back({m[1], {}});
    } else if (!paths.empty() && std::regex_search(line, m, method_line)) {
      std::string method = m[1];
      for (auto& ch : method) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
      paths.back().second.insert(method);
    }
  }
  ASSERT_GT(paths.size(), 30u);
  for (const auto& [path, own_methods] : paths) {
    const auto concrete = std::regex_replace(std::regex_replace(path, std::regex(R"(\{n\})"), "1"),
                                             std::regex(R"(\{[^}]+\})"), "0123456789abcdef");
    std::set<std::string> methods;
    for (const auto& [other, other_methods] : paths) {
      const std::regex template_rx(
          "^" + std::regex_replace(other, std::regex(R"(\{[^}]+\})"), "[^/]+") + "$");
      if (std::regex_match(concrete, template_rx))
        methods.insert(other_methods.begin(), other_methods.end());
    }
    EXPECT_TRUE(
        std::includes(methods.begin(), methods.end(), own_methods.begin(), own_methods.end()));
    std::string allow;
    for (const char* m : {"GET", "HEAD", "POST", "DELETE"}) {
      if (methods.count(m) || (std::string(m) == "HEAD" && methods.count("GET")))
        allow += std::string(m) + ", ";
    }
    allow += "OPTIONS";
    const auto r = c.Options(concrete.c_str());
    ASSERT_TRUE(r) << concrete;
    EXPECT_EQ(r->status, 204) << concrete << ": " << r->body;
    EXPECT_EQ(r->get_header_value("Allow"), allow) << path;
    EXPECT_FALSE(r->has_header("Access-Control-Allow-Origin")) << path;
  }
  const auto r = c.Options("/v1/no-such-thing");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 404);
}

// ---------------------------------------------------------------------------------------------
// CORS.

TEST(Cors, NoCrossOriginAccessByDefault) {
  TestServer s("policies_cors_default", 1, 2);
  auto c = s.client();
  const httplib::Headers foreign = {{"Origin", "https://evil.example"}};
  // A read is answered, but without Allow-Origin a browser gives the page nothing.
  auto r = c.Get("/v1/tracks", foreign);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_FALSE(r->has_header("Access-Control-Allow-Origin"));
  // A preflight is refused.
  r = c.Options("/v1/plans",
                {{"Origin", "https://evil.example"}, {"Access-Control-Request-Method", "POST"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_EQ(slug_of(r), "origin-not-allowed") << r->body;
  EXPECT_FALSE(r->has_header("Access-Control-Allow-Origin"));
  EXPECT_FALSE(r->has_header("Access-Control-Allow-Methods"));
  // A write a page sends without asking first (no body, or a form's) does not run.
  const auto jobs_before = c.Get("/v1/jobs")->body;
  r = c.Post("/v1/jobs/0123456789abcdef/cancel", foreign, "", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403) << r->body;
  r = c.Post("/v1/tracks", foreign, track_body("cors-oval").dump(), "application/json");
  EXPECT_EQ(r->status, 403) << r->body;
  EXPECT_EQ(c.Get("/v1/jobs")->body, jobs_before);
  EXPECT_EQ(c.Get("/v1/tracks")->body.find("cors-oval"), std::string::npos);
  // The server's own pages (the dashboard) write with their origin: same-origin is not
  // cross-origin.
  const httplib::Headers own = {{"Origin", "http://127.0.0.1:" + std::to_string(s.port)}};
  r = c.Post("/v1/tracks", own, track_body("cors-own").dump(), "application/json");
  EXPECT_EQ(r->status, 201) << r->body;
  EXPECT_FALSE(r->has_header("Access-Control-Allow-Origin"));
  // OPTIONS without an Origin: the methods.
  r = c.Options("/v1/tracks");
  EXPECT_EQ(r->status, 204);
  EXPECT_EQ(r->get_header_value("Allow"), "GET, HEAD, POST, OPTIONS");
  EXPECT_FALSE(r->has_header("Vary"));
}

TEST(Cors, NamedOriginsExactly) {
  TestServer s("policies_cors_named", 1, 2, "secret", [](server::ServerConfig& c) {
    c.cors_origins = {"https://pit.example", "http://localhost:5173"};
  });
  auto c = s.client();
  const std::string origin = "https://pit.example";
  // The preflight of a write: methods of the route, the headers a client sends, a max age.
  auto r =
      c.Options("/v1/plans", {{"Origin", origin},
                              {"Access-Control-Request-Method", "POST"},
                              {"Access-Control-Request-Headers", "authorization,content-type"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 204) << r->body;
  EXPECT_EQ(r->get_header_value("Access-Control-Allow-Origin"), origin);
  EXPECT_EQ(r->get_header_value("Vary"), "Origin");
  EXPECT_EQ(r->get_header_value("Access-Control-Allow-Methods"), "GET, HEAD, POST");
  EXPECT_EQ(r->get_header_value("Access-Control-Allow-Headers"),
            "Authorization, Content-Type, X-Request-Id, Idempotency-Key, If-None-Match");
  EXPECT_EQ(r->get_header_value("Access-Control-Max-Age"), "600");
  EXPECT_EQ(r->get_header_value("Allow"), "GET, HEAD, POST, OPTIONS");
  EXPECT_TRUE(r->body.empty());
  r = c.Options("/v1/cars/fits/0123abcd",
                {{"Origin", origin}, {"Access-Control-Request-Method", "GET"}});
  EXPECT_EQ(r->get_header_value("Access-Control-Allow-Methods"), "GET, HEAD, DELETE");
  // The preflight needs no token (browsers never send one with it) and runs nothing: an
  // OPTIONS cannot stand in for the POST.
  r = c.Options("/v1/tracks", {{"Origin", origin},
                               {"Access-Control-Request-Method", "POST"},
                               {"X-HTTP-Method-Override", "POST"}});
  EXPECT_EQ(r->status, 204);
  const auto with_body = raw_until_close(
      s.port, "OPTIONS /v1/tracks HTTP/1.1\r\nHost: 127.0.0.1\r\nOrigin: " + origin +
                  "\r\nContent-Type: application/json\r\nContent-Length: " +
                  std::to_string(track_body("cors-options").dump().size()) + "\r\n\r\n" +
                  track_body("cors-options").dump());
  EXPECT_EQ(status_of(with_body.bytes), 400) << with_body.bytes;
  EXPECT_EQ(c.Get("/v1/tracks")->body.find("cors-options"), std::string::npos);
  // The actual requests: Allow-Origin, Vary and the headers a page needs, errors included.
  r = c.Get("/healthz", {{"Origin", origin}});
  EXPECT_EQ(r->get_header_value("Access-Control-Allow-Origin"), origin);
  EXPECT_EQ(r->get_header_value("Vary"), "Origin");
  const auto exposed = r->get_header_value("Access-Control-Expose-Headers");
  for (const std::string h : {"X-Request-Id", "Location", "Retry-After"})
    EXPECT_NE(exposed.find(h), std::string::npos) << exposed;
  r = c.Post("/v1/tracks", {{"Origin", origin}}, track_body("cors-named").dump(),
             "application/json");
  EXPECT_EQ(r->status, 401) << r->body;  // the token is still needed
  EXPECT_EQ(r->get_header_value("Access-Control-Allow-Origin"), origin);
  r = c.Post("/v1/tracks", {{"Origin", origin}, {"Authorization", "Bearer secret"}},
             track_body("cors-named").dump(), "application/json");
  EXPECT_EQ(r->status, 201) << r->body;
  EXPECT_EQ(r->get_header_value("Access-Control-Allow-Origin"), origin);
  r = c.Get("/v1/plans/0123abcd", {{"Origin", "http://localhost:5173"}});
  EXPECT_EQ(r->status, 404);
  EXPECT_EQ(r->get_header_value("Access-Control-Allow-Origin"), "http://localhost:5173");
  // Exactly: no prefix, suffix, other scheme or port; such origins get nothing.
  for (const std::string other : {"https://pit.example.evil.example", "http://pit.example",
                                  "https://pit.example:8443", "https://evil.example"}) {
    r = c.Get("/healthz", {{"Origin", other}});
    EXPECT_FALSE(r->has_header("Access-Control-Allow-Origin")) << other;
    EXPECT_EQ(r->get_header_value("Vary"), "Origin") << other;
    r = c.Options("/v1/plans", {{"Origin", other}, {"Access-Control-Request-Method", "POST"}});
    EXPECT_EQ(r->status, 403) << other;
  }
}

// ---------------------------------------------------------------------------------------------
// Storage that cannot be written.

TEST(Storage, ReadinessReportsWritableStorage) {
  TestServer s("policies_ready", 1, 2);
  auto c = s.client();
  auto r = c.Get("/readyz");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  const auto ready = body_json(r);
  EXPECT_EQ(ready["database_writable"], true);
  EXPECT_EQ(ready["files_writable"], true);
  EXPECT_EQ(ready["failed"], json::array());
  // The probe leaves nothing behind.
  EXPECT_TRUE(files_under(s.ctx().files_dir).empty());
}

// Another process holding the database's write lock: every write waits its busy timeout, then
// is 503 storage-unavailable with Retry-After; readiness says which check failed.
TEST(Storage, EveryWriteRouteIs503WhenTheDatabaseRefusesWrites) {
  TestServer s("policies_db_locked", 2, 4, "",
               [](server::ServerConfig& c) { c.storage_busy_timeout_ms = 300; });
  auto c = s.client();
  // An MPC session to post a lap to, made while the database still takes writes.
  auto session =
      c.Post("/v1/mpc/sessions", json{{"track", "bahrain"}, {"laps", 20}, {"fuel_kg", 40.0}}.dump(),
             "application/json");
  ASSERT_EQ(session->status, 201) << session->body;
  const std::string session_id = body_json(session)["id"];
  const auto car = builtin_document(s, "cars", "f1-2021", "policy-car");
  const auto rules = builtin_document(s, "regulations", "f1-2014-2021", "policy-rules");
  auto grid = tiny_grid();
  grid["name"] = "policy-tiny";

  storage::Database locker((s.dir / "service.db").string());
  locker.exec("BEGIN IMMEDIATE");
  auto ready = c.Get("/readyz");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 503) << ready->body;
  EXPECT_EQ(body_json(ready)["failed"], json::array({"database_writable"})) << ready->body;
  EXPECT_EQ(body_json(ready)["database_writable"], false);
  expect_no_path(ready->body, s);

  const std::vector<std::pair<std::string, json>> writes = {
      {"/v1/tracks", track_body("policy-oval")},
      {"/v1/cars", car},
      {"/v1/regulations", rules},
      {"/v1/laps", {{"track", "bahrain"}, {"method", "qss"}, {"step_m", 10.0}}},
      {"/v1/maps", {{"track", "bahrain"}, {"grid", grid}, {"step_m", 25.0}}},
      {"/v1/plans", {{"track", "bahrain"}, {"laps", 20}, {"fuel_kg", 40.3}}},
      {"/v1/sweeps",
       {{"track", "bahrain"},
        {"laps", 20},
        {"from_kg", 38.0},
        {"to_kg", 44.0},
        {"points", 3},
        {"refine", false}}},
      {"/v1/mpc/sessions", {{"track", "bahrain"}, {"laps", 20}, {"fuel_kg", 40.1}}},
      {"/v1/mpc/sessions/" + session_id + "/laps",
       {{"lap", 2}, {"fuel_mj", 40.0 * 43.44 / 20.0}, {"battery_mj", 4.0}}},
      {"/v1/batches",
       {{"items",
         json::array({{{"kind", "plan"}, {"request", {{"track", "bahrain"}, {"laps", 20}}}}})}}},
      {"/v1/cars/fits", car_fit_body()},
  };
  for (const auto& [path, body] : writes) {
    const auto w = c.Post(path.c_str(), body.dump(), "application/json");
    ASSERT_TRUE(w) << path;
    EXPECT_EQ(w->status, 503) << path << ": " << w->body.substr(0, 400);
    EXPECT_EQ(slug_of(w), "storage-unavailable") << path;
    EXPECT_EQ(w->get_header_value("Content-Type"), "application/problem+json") << path;
    EXPECT_EQ(w->get_header_value("Retry-After"), "5") << path;
    expect_no_path(w->body, s);
    EXPECT_EQ(w->body.find("database is locked"), std::string::npos) << w->body;
  }
  // Reads go on (WAL: readers do not wait for the writer).
  EXPECT_EQ(c.Get("/v1/tracks")->status, 200);
  EXPECT_EQ(c.Get(("/v1/mpc/sessions/" + session_id).c_str())->status, 200);

  locker.exec("ROLLBACK");
  EXPECT_EQ(c.Get("/readyz")->status, 200);
  const auto again = c.Post("/v1/cars", car.dump(), "application/json");
  EXPECT_EQ(again->status, 201) << again->body;
}

// Cancelling a queued job writes its state: refused as the other writes are.
TEST(Storage, ACancelThatCannotBeStoredIs503) {
  TestServer s("policies_db_cancel", 1, 1, "",
               [](server::ServerConfig& c) { c.storage_busy_timeout_ms = 300; });
  auto c = s.client();
  // The one job thread waits for a compute slot with the first batch; the second stays queued.
  auto held = hold_compute_slots(s.ctx().compute, 2);
  std::vector<std::string> jobs;
  for (const double fuel : {40.0, 40.5}) {
    const json item = {{"kind", "plan"},
                       {"request", {{"track", "bahrain"}, {"laps", 20}, {"fuel_kg", fuel}}}};
    const json body = {{"items", json::array({item})}};
    const auto r = c.Post("/v1/batches", body.dump(), "application/json");
    ASSERT_EQ(r->status, 202) << r->body;
    jobs.push_back(body_json(r)["job"]["id"]);
  }
  const auto queued = wait_job(
      c, jobs[1], [](const json& j) { return j.value("state", "") == "queued"; }, 60);
  ASSERT_EQ(queued["state"], "queued") << queued;
  {
    storage::Database locker((s.dir / "service.db").string());
    locker.exec("BEGIN IMMEDIATE");
    const auto r = c.Post(("/v1/jobs/" + jobs[1] + "/cancel").c_str(), "", "application/json");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 503) << r->body;
    EXPECT_EQ(slug_of(r), "storage-unavailable");
    locker.exec("ROLLBACK");
  }
  for (const auto& id : jobs)
    c.Post(("/v1/jobs/" + id + "/cancel").c_str(), "", "application/json");
  for (auto& t : held) s.ctx().compute.cancel(t);
  for (auto& t : held) s.ctx().compute.wait(t);
  EXPECT_EQ(c.Get("/healthz")->status, 200);
}

// The stored files' folder gone (a file in its place, as a volume that failed to mount would
// leave it): the file-storing writes are 503, readiness names the check, and nothing names the
// folder.
TEST(Storage, FileStoringWritesAre503WhenTheFilesFolderCannotBeWritten) {
  TestServer s("policies_files", 1, 2);
  auto c = s.client();
  const auto car = builtin_document(s, "cars", "f1-2021", "policy-car");
  const auto rules = builtin_document(s, "regulations", "f1-2014-2021", "policy-rules");
  auto grid = tiny_grid();
  grid["name"] = "policy-tiny";
  const auto files = s.ctx().files_dir;
  fs::remove_all(files);
  std::ofstream(files) << "not a folder\n";

  auto ready = c.Get("/readyz");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 503) << ready->body;
  EXPECT_EQ(body_json(ready)["failed"], json::array({"files_writable"})) << ready->body;
  expect_no_path(ready->body, s);
  const std::vector<std::pair<std::string, json>> writes = {
      {"/v1/tracks", track_body("policy-oval")},
      {"/v1/tracks", {{"name", "policy-csv"}, {"csv", "# x_m,y_m\n0,0\n5,0\n10,0\n"}}},
      {"/v1/cars", car},
      {"/v1/regulations", rules},
      {"/v1/maps", {{"track", "bahrain"}, {"grid", grid}, {"step_m", 25.0}}},
  };
  for (const auto& [path, body] : writes) {
    const auto w = c.Post(path.c_str(), body.dump(), "application/json");
    ASSERT_TRUE(w) << path;
    EXPECT_EQ(w->status, 503) << path << ": " << w->body;
    EXPECT_EQ(slug_of(w), "storage-unavailable") << path;
    EXPECT_EQ(w->get_header_value("Retry-After"), "5") << path;
    expect_no_path(w->body, s);
    EXPECT_EQ(w->body.find("Not a directory"), std::string::npos) << w->body;
  }

  fs::remove(files);
  fs::create_directories(files);
  EXPECT_EQ(c.Get("/readyz")->status, 200);
  EXPECT_EQ(c.Post("/v1/tracks", track_body("policy-oval").dump(), "application/json")->status,
            201);
}

// A write that fails after the temporary file was made (here the rename: a folder holds the
// file's name) removes it.
TEST(Storage, AFailedWriteLeavesNoTemporaryFile) {
  TestServer s("policies_tmp", 1, 2);
  auto c = s.client();
  const auto body = track_body("policy-blocked");
  const auto blocker =
      s.ctx().files_dir / "tracks" / (server::inputs_hash_of("track", body) + ".json");
  fs::create_directories(blocker);
  std::ofstream(blocker / "keep") << "x";
  const auto r = c.Post("/v1/tracks", body.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503) << r->body;
  expect_no_path(r->body, s);
  for (const auto& f : files_under(s.ctx().files_dir))
    EXPECT_EQ(f.filename(), "keep") << "left behind: " << f.filename();
  // A track the file is made for but that is not one: no file stays either.
  const auto bad =
      c.Post("/v1/tracks", json{{"name", "policy-bad"}, {"csv", "# x_m,y_m\n0,0\n1,1\n"}}.dump(),
             "application/json");
  EXPECT_EQ(bad->status, 400) << bad->body;
  expect_no_path(bad->body, s);
  for (const auto& f : files_under(s.ctx().files_dir))
    EXPECT_EQ(f.filename(), "keep") << "left behind: " << f.filename();
}

// ---------------------------------------------------------------------------------------------
// Stored names and files.

TEST(StoredObjects, NamesFollowOneRule) {
  TestServer s("policies_names", 1, 2);
  auto c = s.client();
  const std::string rule = "1..64 characters of [a-z0-9._-]";
  auto car = builtin_document(s, "cars", "f1-2021", "My Car");
  auto rules = builtin_document(s, "regulations", "f1-2014-2021", std::string(65, 'r'));
  auto grid = tiny_grid();
  grid["name"] = "tiny grid";
  auto fit = car_fit_body();
  fit["name"] = "Fitted/Car";
  const std::vector<std::tuple<std::string, json, std::string>> cases = {
      {"/v1/tracks", track_body("Oval Track"), "/name"},
      {"/v1/tracks", track_body(std::string(300, 'o')), "/name"},
      {"/v1/cars", car, "/name"},
      {"/v1/regulations", rules, "/name"},
      {"/v1/maps", {{"track", "bahrain"}, {"grid", grid}}, "/grid/name"},
      {"/v1/cars/fits", fit, "/name"},
  };
  for (const auto& [path, body, pointer] : cases) {
    const auto r = c.Post(path.c_str(), body.dump(), "application/json");
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 400) << path << ": " << r->body.substr(0, 300);
    EXPECT_EQ(first_error(r).value("path", ""), pointer) << path << ": " << r->body.substr(0, 300);
    EXPECT_EQ(first_error(r).value("limit", ""), rule) << path;
    EXPECT_EQ(r->body.find("Oval Track"), std::string::npos) << "echoed: " << r->body;
  }
  EXPECT_TRUE(files_under(s.ctx().files_dir / "tracks").empty());
  EXPECT_TRUE(files_under(s.ctx().files_dir / "grids").empty());
}

TEST(StoredObjects, FilesAreCompactAndBoundedBeforeTheyAreWritten) {
  TestServer s("policies_files_limit", 1, 2, "",
               [](server::ServerConfig& c) { c.limits.max_stored_file_bytes = 4096; });
  auto c = s.client();
  const auto body = track_body("policy-compact");
  auto r = c.Post("/v1/tracks", body.dump(), "application/json");
  ASSERT_EQ(r->status, 201) << r->body;
  const std::string id = body_json(r)["id"];
  std::ifstream in(s.ctx().files_dir / "tracks" / (id + ".json"));
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), body["segments"].dump() + "\n");

  std::string csv = "# x_m,y_m\n";
  for (int i = 0; csv.size() <= 4096; ++i) csv += std::to_string(i) + ".0,0.0\n";
  r = c.Post("/v1/tracks", json{{"name", "policy-long"}, {"csv", csv}}.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413) << r->body;
  EXPECT_EQ(slug_of(r), "payload-too-large");
  EXPECT_EQ(first_error(r).value("path", ""), "/csv") << r->body;
  EXPECT_EQ(first_error(r).value("limit", ""), "<= 4096 bytes") << r->body;
  // Nothing was written for it.
  const auto stored = files_under(s.ctx().files_dir / "tracks");
  ASSERT_EQ(stored.size(), 1u);
  EXPECT_EQ(stored[0].filename(), id + ".json");
}

}  // namespace
}  // namespace pitwall::server_test
