// Hostile clients: bodies built to exhaust the stack (deep nesting), values nlohmann refuses or
// reads as another type (1e400, a non-string kind), names that are not file names (300 bytes),
// byte ranges that multiply an answer, and refused requests whose unread body would be taken
// for a second request. Every answer must be below 500, problem+json when 4xx, without a path
// of the server, and the server must answer /healthz afterwards.
#include <gtest/gtest.h>

#include <string>
#include <vector>

// First: it includes Eigen before httplib.h (see there).
#include "tests/server/server_support.hpp"

#include "api/data_dir.hpp"
#include "server/problem.hpp"

namespace pitwall::server_test {
namespace {

std::string deep_objects(int depth) {
  std::string s = R"({"track": "bahrain", "x": )";
  for (int i = 0; i < depth; ++i) s += R"({"a": )";
  s += "1";
  s.append(static_cast<std::size_t>(depth), '}');
  return s + "}";
}

std::string deep_arrays(int depth) {
  std::string s = R"({"track": "bahrain", "x": )";
  s.append(static_cast<std::size_t>(depth), '[');
  s.append(static_cast<std::size_t>(depth), ']');
  return s + "}";
}

// Empty when `r` is a well-formed client error, else what is wrong with it.
std::string client_problem(const httplib::Result& r) {
  if (!r) return "no answer";
  const auto where = std::to_string(r->status) + " " + r->body.substr(0, 300);
  if (r->status < 400 || r->status >= 500) return "status " + where;
  if (r->get_header_value("Content-Type") != "application/problem+json") {
    return "content type " + r->get_header_value("Content-Type") + ": " + where;
  }
  const auto doc = json::parse(r->body, nullptr, false);
  if (!doc.is_object() || doc.value("status", 0) != r->status) return "not a problem: " + where;
  for (const std::string& path : {api::data_dir().string(), std::string(PITWALL_SOURCE_DIR),
                                  fs::temp_directory_path().string()}) {
    if (r->body.find(path) != std::string::npos) return "names the path " + path + ": " + where;
  }
  if (r->body.find("json.exception") != std::string::npos ||
      r->body.find("filesystem error") != std::string::npos) {
    return "carries exception text: " + where;
  }
  return "";
}

void expect_alive(const TestServer& s) {
  auto c = s.client();
  const auto r = c.Get("/healthz");
  ASSERT_TRUE(r) << "the server no longer answers";
  EXPECT_EQ(r->status, 200);
}

std::size_t answers_in(const std::string& bytes) {
  std::size_t n = 0;
  for (auto at = bytes.find("HTTP/1.1 "); at != std::string::npos;
       at = bytes.find("HTTP/1.1 ", at + 1))
    ++n;
  return n;
}

TEST(HostileBodies, DeepNestingIsRefusedOnEveryComputeRoute) {
  TestServer s("hostile_deep", 1, 2);
  auto c = s.client();
  const auto objects = deep_objects(70000);
  const auto arrays = deep_arrays(200000);
  for (const std::string route :
       {"/v1/plans", "/v1/laps", "/v1/maps", "/v1/sweeps", "/v1/mpc/sessions", "/v1/batches"}) {
    for (const auto* body : {&objects, &arrays}) {
      const auto r = c.Post(route.c_str(), *body, "application/json");
      ASSERT_EQ(client_problem(r), "") << route;
      EXPECT_EQ(r->status, 400) << route;
      EXPECT_EQ(body_json(r).value("type", ""), "https://pitwall.dev/problems/body-too-complex");
      EXPECT_EQ(first_error(r).value("limit", ""), "depth <= 64") << route;
    }
  }
  // At the limit itself the gate lets the body through to the use case's own checks.
  const auto r = c.Post("/v1/plans", deep_objects(60), "application/json");
  ASSERT_EQ(client_problem(r), "");
  EXPECT_NE(body_json(r).value("type", ""), "https://pitwall.dev/problems/body-too-complex");
  expect_alive(s);
}

TEST(HostileBodies, ListAndValueLimitsNameThePath) {
  TestServer s("hostile_counts", 1, 2);
  auto c = s.client();
  std::string long_list = R"({"track": "bahrain", "points": [)";
  for (int i = 0; i <= 10000; ++i) long_list += i ? ",1" : "1";
  long_list += "]}";
  auto r = c.Post("/v1/plans", long_list, "application/json");
  ASSERT_EQ(client_problem(r), "");
  EXPECT_EQ(first_error(r).value("path", ""), "/points");
  EXPECT_EQ(first_error(r).value("limit", ""), "<= 10000 items");

  std::string many = R"({"track": "bahrain", "x": [)";
  for (int i = 0; i < 11; ++i) {
    many += i ? ",[" : "[";
    for (int k = 0; k < 10000; ++k) many += k ? ",0" : "0";
    many += "]";
  }
  many += "]}";
  r = c.Post("/v1/plans", many, "application/json");
  ASSERT_EQ(client_problem(r), "");
  EXPECT_EQ(first_error(r).value("limit", ""), "<= 100000 values");

  const std::string huge_string =
      R"({"track": "bahrain", "x": ")" + std::string((4u << 20) + 1, 'a') + "\"}";
  r = c.Post("/v1/plans", huge_string, "application/json");
  ASSERT_EQ(client_problem(r), "");
  EXPECT_EQ(first_error(r).value("path", ""), "/x");
  EXPECT_EQ(first_error(r).value("limit", ""), "<= 4194304 bytes");
  expect_alive(s);
}

TEST(HostileInput, NumberOutOfRangeIs400WithItsPath) {
  TestServer s("hostile_number", 1, 2);
  auto c = s.client();
  for (const std::string route : {"/v1/plans", "/v1/sweeps", "/v1/laps"}) {
    const auto r =
        c.Post(route.c_str(), R"({"track": "bahrain", "laps": 1e400})", "application/json");
    ASSERT_EQ(client_problem(r), "") << route;
    EXPECT_EQ(r->status, 400);
    EXPECT_EQ(first_error(r).value("path", ""), "/laps") << route;
  }
  const auto r =
      c.Post("/v1/plans", R"({"track": "bahrain", "pit_laps": [3, -1e999]})", "application/json");
  ASSERT_EQ(client_problem(r), "");
  EXPECT_EQ(first_error(r).value("path", ""), "/pit_laps/1");
  expect_alive(s);
}

TEST(HostileInput, BatchItemKindThatIsNotAStringIs400) {
  TestServer s("hostile_kind", 1, 2);
  auto c = s.client();
  for (const std::string kind : {"5", "null", "[\"plan\"]", "{\"a\": 1}"}) {
    const auto r = c.Post("/v1/batches", R"({"items": [{"kind": )" + kind + R"(, "request": {}}]})",
                          "application/json");
    ASSERT_EQ(client_problem(r), "") << kind;
    EXPECT_EQ(r->status, 400);
    EXPECT_EQ(first_error(r).value("path", ""), "/items/0") << kind;
  }
  expect_alive(s);
}

TEST(HostileInput, BadTrackUploadsNameTheRequestMember) {
  TestServer s("hostile_tracks", 1, 2);
  auto c = s.client();
  const json segments = {{"name", "oval"},
                         {"segments", {{{"kind", "straight"}, {"length_m", 1e308}}}}};
  auto r = c.Post("/v1/tracks", json{{"name", "oval"}, {"segments", segments}}.dump(),
                  "application/json");
  ASSERT_EQ(client_problem(r), "");
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(first_error(r).value("path", ""), "/segments/segments/0/length_m") << r->body;
  EXPECT_EQ(first_error(r).value("limit", ""), "0.01 m <= length <= 100000 m") << r->body;
  r = c.Post("/v1/tracks", json{{"name", "my-line"}, {"csv", "# a,b\n0,0\n5,0\n"}}.dump(),
             "application/json");
  ASSERT_EQ(client_problem(r), "");
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(first_error(r).value("path", ""), "/csv") << r->body;
  EXPECT_EQ(r->body.find(".csv"), std::string::npos) << "names the stored file: " << r->body;
  expect_alive(s);
}

TEST(HostileInput, LongNamesAre400NamingTheFieldWithoutAPath) {
  TestServer s("hostile_names", 1, 2);
  auto c = s.client();
  const std::string name(300, 'a');
  for (const std::string field : {"track", "car", "grid", "regulations"}) {
    for (const std::string route : {"/v1/maps", "/v1/plans"}) {
      json body = {{field, name}};
      if (field != "track") body["track"] = "bahrain";
      const auto r = c.Post(route.c_str(), body.dump(), "application/json");
      ASSERT_EQ(client_problem(r), "") << field << " " << route;
      EXPECT_EQ(r->status, 400) << field << " " << route;
    }
  }
  const auto r = c.Post("/v1/maps", json{{"car", name}}.dump(), "application/json");
  EXPECT_EQ(first_error(r).value("path", ""), "/car");
  EXPECT_EQ(first_error(r).value("limit", ""), "1..64 characters of [a-z0-9._-]");
  expect_alive(s);
}

TEST(HostileRange, StaticFilesServeAtMostOneRange) {
  TestServer s("hostile_range", 1, 2);
  auto c = s.client();
  std::string many = "bytes=";
  for (int i = 0; i < 880; ++i) many += "0-999999,";
  auto r = c.Get("/openapi.yaml", {{"Range", many}});
  ASSERT_EQ(client_problem(r), "");
  EXPECT_EQ(r->status, 416);
  EXPECT_LT(r->body.size(), 1000u);

  const auto whole = c.Get("/openapi.yaml");
  ASSERT_TRUE(whole);
  ASSERT_EQ(whole->status, 200);
  r = c.Get("/openapi.yaml", {{"Range", "bytes=0-3"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 206);
  EXPECT_EQ(r->body, whole->body.substr(0, 4));
  EXPECT_EQ(r->get_header_value("Content-Range"),
            "bytes 0-3/" + std::to_string(whole->body.size()));
  r = c.Get("/openapi.yaml", {{"Range", "bytes=-5"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 206);
  EXPECT_EQ(r->body, whole->body.substr(whole->body.size() - 5));
  r = c.Get("/openapi.yaml", {{"Range", "bytes=999999999-"}});
  ASSERT_EQ(client_problem(r), "");
  EXPECT_EQ(r->status, 416);
  r = c.Get("/openapi.yaml", {{"Range", "bytes=0-1,x"}});
  ASSERT_EQ(client_problem(r), "");
  EXPECT_EQ(r->status, 416);
  expect_alive(s);
}

TEST(HostileRange, ApiAndErrorAnswersIgnoreRange) {
  TestServer s("hostile_range_api", 1, 2);
  auto c = s.client();
  auto r = c.Get("/v1/plans/ffff", {{"Range", "bytes=0-3"}});
  ASSERT_EQ(client_problem(r), "");
  EXPECT_EQ(r->status, 404);
  EXPECT_TRUE(body_json(r).is_object()) << r->body;
  EXPECT_FALSE(r->has_header("Content-Range"));
  r = c.Get("/healthz", {{"Range", "bytes=0-1,2-3"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(body_json(r).value("status", ""), "ok");
  r = c.Post("/v1/plans", "{", "application/json");
  ASSERT_EQ(client_problem(r), "");
  r = c.Get("/v1/tracks", {{"Range", "bytes=0-0"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_TRUE(body_json(r).is_object() || body_json(r).is_array()) << r->body.substr(0, 100);
}

TEST(HostileDesync, RefusedRequestAnswersOnceAndCloses) {
  TestServer s("hostile_desync", 1, 2, "secret");
  const std::string inner = "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  const auto length = std::to_string(inner.size());
  struct Case {
    int status;
    std::string head;
  };
  const std::vector<Case> cases = {
      {415,
       "POST /v1/plans HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: keep-alive\r\nContent-Type: "
       "text/plain\r\nAuthorization: Bearer secret\r\nContent-Length: " +
           length + "\r\n\r\n"},
      {401,
       "POST /v1/plans HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
       "Content-Length: " +
           length + "\r\n\r\n"},
      // DELETE is a write: the token first.
      {401, "DELETE /v1/plans/" + std::string(64, 'a') +
                " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                "Content-Length: " +
                length + "\r\n\r\n"},
      {400, "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: " + length + "\r\n\r\n"},
      {400, "HEAD /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: " + length + "\r\n\r\n"},
      {411, "POST /v1/plans HTTP/1.1\r\nHost: 127.0.0.1\r\nTransfer-Encoding: chunked\r\n\r\n"},
      // Announces more than the limit: the server refuses before reading any of it.
      {413,
       "POST /v1/plans HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
       "Authorization: Bearer secret\r\nContent-Length: 99999999\r\n\r\n"},
  };
  for (const auto& k : cases) {
    const auto got = raw_until_close(s.port, k.head + inner);
    EXPECT_TRUE(got.closed) << k.status << ": the connection stayed open";
    EXPECT_EQ(answers_in(got.bytes), 1u) << k.status << ":\n" << got.bytes;
    EXPECT_EQ(status_of(got.bytes), k.status) << got.bytes;
    EXPECT_NE(got.bytes.find("Connection: close"), std::string::npos) << got.bytes;
    EXPECT_NE(got.bytes.find("application/problem+json"), std::string::npos) << got.bytes;
  }
  // An accepted request keeps its connection: a second request on it, sent after the first
  // answer (httplib 0.11.4 does not read pipelined requests before the keep-alive wait).
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(s.port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  std::string got;
  for (const std::string& request :
       {inner,
        std::string("GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n")}) {
    ASSERT_EQ(::send(fd, request.data(), request.size(), MSG_NOSIGNAL),
              static_cast<ssize_t>(request.size()));
    const auto before = answers_in(got);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < until &&
           (answers_in(got) == before ||
            got.find("\r\n\r\n", got.rfind("HTTP/1.1 ")) == std::string::npos)) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      char buf[4096];
      const auto n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) break;
      got.append(buf, static_cast<std::size_t>(n));
    }
  }
  ::close(fd);
  EXPECT_EQ(answers_in(got), 2u) << got;
  // With the token a DELETE reaches its route: no such plan.
  auto c = s.client();
  c.set_bearer_token_auth("secret");
  const auto gone = c.Delete(("/v1/plans/" + std::string(64, 'a')).c_str());
  ASSERT_TRUE(gone);
  EXPECT_EQ(gone->status, 404) << gone->body;
  expect_alive(s);
}

TEST(HostileInput, AnAnswerListsABoundedNumberOfProblems) {
  std::vector<engine::FieldProblem> many;
  for (int i = 0; i < 1000; ++i) {
    many.push_back({"request body: events/pit_stops/" + std::to_string(i) + "/in_lap",
                    "must be >= 1", ">= 1"});
  }
  const auto doc = server::problem_from_input_error(engine::InputError(many)).to_json();
  ASSERT_EQ(doc["errors"].size(), server::kListedProblems);
  EXPECT_EQ(doc["errors"][0]["path"], "/events/pit_stops/0/in_lap");
  EXPECT_EQ(doc.value("errors_total", 0), 1000);
  EXPECT_EQ(doc["detail"], "1000 problems, see errors");
  // A few problems are all listed, without a count.
  many.resize(3);
  const auto few = server::problem_from_input_error(engine::InputError(many)).to_json();
  EXPECT_EQ(few["errors"].size(), 3u);
  EXPECT_FALSE(few.contains("errors_total"));
}

}  // namespace
}  // namespace pitwall::server_test
