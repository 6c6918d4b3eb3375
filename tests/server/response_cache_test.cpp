// The in-memory answers of stored plans (server/response_cache.hpp): bounded, least recently
// used first out, never kept across a change that raced with the fill; and end to end, a
// repeated plan is answered from memory with the very bytes of the uncached path, and a stored
// object that changes (a new result, a failed plan recomputed) or other inputs give another
// answer, never the kept one.
#include <gtest/gtest.h>

// First: it includes Eigen before httplib.h (see there).
#include "tests/server/server_support.hpp"

#include "server/http_util.hpp"
#include "server/response_cache.hpp"

namespace pitwall::server_test {
namespace {

using server::ResponseCache;

std::string bytes(char c, std::size_t n) {
  return std::string(n, c);
}

TEST(ResponseCache, StaysWithinItsBoundDroppingTheLeastRecentlyUsed) {
  ResponseCache cache(1000);  // bodies up to 125 bytes are kept
  for (int i = 0; i < 10; ++i) {
    cache.put("plan", std::to_string(i), bytes('a', 100), cache.ticket());
  }
  ASSERT_NE(cache.find("plan", "0"), nullptr);  // now the most recently used
  cache.put("plan", "10", bytes('b', 100), cache.ticket());
  cache.put("plan", "11", bytes('b', 100), cache.ticket());
  const auto s = cache.stats();
  EXPECT_LE(s.bytes, 1000u);
  EXPECT_EQ(s.entries, 10u);
  EXPECT_EQ(s.evictions, 2u);
  EXPECT_NE(cache.find("plan", "0"), nullptr);
  EXPECT_EQ(cache.find("plan", "1"), nullptr);
  EXPECT_EQ(cache.find("plan", "2"), nullptr);
  EXPECT_EQ(*cache.find("plan", "11"), bytes('b', 100));
  cache.put("plan", "big", bytes('c', 126), cache.ticket());
  EXPECT_EQ(cache.find("plan", "big"), nullptr);
  EXPECT_EQ(cache.find("sweep", "0"), nullptr);  // kinds are apart
}

TEST(ResponseCache, AnswersMadeBeforeAChangeAreNotKept) {
  ResponseCache cache(1 << 20);
  cache.put("plan", "a", "old", cache.ticket());
  cache.invalidate("plan", "a");
  EXPECT_EQ(cache.find("plan", "a"), nullptr);
  // A fill that read the store before a change was committed must not keep what it read.
  const auto ticket = cache.ticket();
  cache.invalidate("plan", "a");
  cache.put("plan", "a", "read before the change", ticket);
  EXPECT_EQ(cache.find("plan", "a"), nullptr);
  // A new private root changes what public_document hides: everything kept goes.
  cache.put("plan", "b", "made with the old roots", cache.ticket());
  ASSERT_NE(cache.find("plan", "b"), nullptr);
  server::add_private_root("/nonexistent/pitwall-response-cache-test");
  EXPECT_EQ(cache.find("plan", "b"), nullptr);
}

class ResponseCacheServer : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = new TestServer("response-cache"); }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  static TestServer& srv() { return *server_; }
  static httplib::Result post(const json& body) {
    auto c = srv().client();
    return c.Post("/v1/plans", body.dump(), "application/json");
  }
  static double metric(const std::string& name) {
    const auto text = srv().client().Get("/metrics")->body;
    const auto at = text.find("\n" + name + " ");
    return at == std::string::npos ? -1.0 : std::stod(text.substr(at + name.size() + 2));
  }
  static TestServer* server_;
};
TestServer* ResponseCacheServer::server_ = nullptr;

TEST_F(ResponseCacheServer, ARepeatedPlanIsTheUncachedAnswerFromMemoryUntilItChanges) {
  const json body = {{"track", "bahrain"}, {"laps", 20}, {"fuel_kg", 40.5}};
  const auto first = post(body);
  ASSERT_TRUE(first);
  ASSERT_EQ(first->status, 201) << first->body;
  EXPECT_EQ(first->get_header_value("X-Pitwall-Cache"), "miss");
  const std::string id = body_json(first)["id"];

  const double hits = metric("pitwall_response_cache_hits_total");
  const auto again = post(body);
  ASSERT_EQ(again->status, 200) << again->body;
  EXPECT_EQ(again->get_header_value("X-Pitwall-Cache"), "hit");
  EXPECT_TRUE(again->body == first->body) << "a different body";
  // The bytes the uncached path makes from the stored record now.
  const auto record = srv().ctx().store.find_object("plan", id);
  ASSERT_TRUE(record);
  EXPECT_TRUE(again->body == server::json_text(server::object_json(*record)))
      << "not the uncached bytes";
  const auto got = srv().client().Get(("/v1/plans/" + id).c_str());
  EXPECT_EQ(got->get_header_value("X-Pitwall-Cache"), "hit");
  EXPECT_TRUE(got->body == first->body) << "a different body";
  EXPECT_EQ(metric("pitwall_response_cache_hits_total"), hits + 2);
  EXPECT_GE(metric("pitwall_response_cache_entries"), 1.0);

  // The stored result changes (as a finished post-evaluation job changes it): the next answer
  // is the new one, read from the store, and then kept.
  auto changed = json::parse(record->result_json);
  changed["gain_s"] = 123.0;
  srv().ctx().store.update_object("plan", id, "ready", changed.dump());
  const auto after = post(body);
  EXPECT_EQ(after->status, 200);
  EXPECT_EQ(after->get_header_value("X-Pitwall-Cache"), "miss");
  EXPECT_TRUE(after->body != first->body) << "the kept body";
  EXPECT_EQ(body_json(after)["result"]["gain_s"], 123.0);
  const auto kept = post(body);
  EXPECT_EQ(kept->get_header_value("X-Pitwall-Cache"), "hit");
  EXPECT_TRUE(kept->body == after->body) << "a different body";

  // A failed object is never answered: the plan is solved again and stored anew (201).
  srv().ctx().store.update_object("plan", id, "failed", "null");
  EXPECT_EQ(srv().client().Get(("/v1/plans/" + id).c_str())->get_header_value("X-Pitwall-Cache"),
            "miss");
  const auto solved = post(body);
  ASSERT_EQ(solved->status, 201) << solved->body;
  EXPECT_EQ(solved->get_header_value("X-Pitwall-Cache"), "miss");
  EXPECT_EQ(body_json(solved)["status"], "ready");
  EXPECT_EQ(body_json(solved)["result"]["gain_s"], body_json(first)["result"]["gain_s"]);

  // Other inputs: another plan, another answer.
  const auto other = post({{"track", "bahrain"}, {"laps", 20}, {"fuel_kg", 41.0}});
  ASSERT_EQ(other->status, 201) << other->body;
  EXPECT_EQ(other->get_header_value("X-Pitwall-Cache"), "miss");
  EXPECT_NE(body_json(other)["id"], id);
  EXPECT_NE(body_json(other)["result"], body_json(first)["result"]);
}

}  // namespace
}  // namespace pitwall::server_test
