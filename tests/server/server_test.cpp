// The HTTP service end to end: a real server on a loopback port with real solver worker
// processes. Ops endpoints, every error class (malformed, unknown id, media type, too large,
// chunked and length-less bodies, fields out of range named by JSON pointer, physically
// impossible), a lap solved in a worker, a plan cached by its inputs, a full queue, job cancel,
// and that the shipped maps are hidden from the tests.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <thread>

// First: it includes Eigen before httplib.h (see there).
#include "tests/server/server_support.hpp"

#include "api/version.hpp"
#include "server/problem.hpp"
#include "server/request_limits.hpp"

namespace pitwall::server_test {
namespace {

class ServiceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = new TestServer("service"); }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  static TestServer& srv() { return *server_; }
  static httplib::Result post(const std::string& path, const json& body) {
    static thread_local httplib::Client c = srv().client();
    return c.Post(path.c_str(), body.dump(), "application/json");
  }
  static void expect_problem(const httplib::Result& r, int status, const std::string& slug) {
    ASSERT_TRUE(r) << "no response";
    EXPECT_EQ(r->status, status) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
    const auto doc = json::parse(r->body);
    EXPECT_EQ(doc["type"], "https://pitwall.dev/problems/" + slug) << r->body;
    EXPECT_EQ(doc["status"], status);
    EXPECT_TRUE(doc["title"].is_string());
  }
  static double solver_seconds() {
    auto c = srv().client();
    const auto text = c.Get("/metrics")->body;
    const auto at = text.find("\npitwall_solver_seconds_total ");
    return std::stod(text.substr(at + 30));
  }
  static TestServer* server_;
};
TestServer* ServiceTest::server_ = nullptr;

TEST_F(ServiceTest, HealthReadinessAndMetrics) {
  auto c = srv().client();
  // One connection: the server records a request's metrics after writing its response, on
  // the connection's thread, so the next request on it sees them.
  c.set_keep_alive(true);
  auto r = c.Get("/healthz");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(body_json(r), json({{"status", "ok"}, {"version", api::kVersion}})) << r->body;
  r = c.Get("/readyz");
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(body_json(r)["status"], "ready");
  EXPECT_EQ(body_json(r)["workers"], 2);
  r = c.Get("/metrics");
  EXPECT_EQ(r->status, 200);
  EXPECT_NE(r->body.find("pitwall_http_requests_total{route=\"/readyz\",status=\"200\"} 1"),
            std::string::npos)
      << r->body;
  EXPECT_NE(r->body.find("pitwall_http_request_duration_seconds_bucket{route=\"/healthz\""),
            std::string::npos);
  EXPECT_NE(r->body.find("pitwall_jobs{state=\"running\"}"), std::string::npos);
  EXPECT_NE(r->body.find("pitwall_queue_depth 0"), std::string::npos);
  EXPECT_NE(
      r->body.find("\npitwall_build_info{version=\"" + std::string(api::kVersion) + "\"} 1\n"),
      std::string::npos)
      << r->body;
  EXPECT_FALSE(r->get_header_value("X-Request-Id").empty());
  // A client's plain request id is kept; anything else is replaced, never echoed.
  r = c.Get("/healthz", {{"X-Request-Id", "abc-123"}});
  EXPECT_EQ(r->get_header_value("X-Request-Id"), "abc-123");
  r = c.Get("/healthz", {{"X-Request-Id", "<script>"}});
  EXPECT_EQ(r->get_header_value("X-Request-Id").find('<'), std::string::npos);
}

TEST_F(ServiceTest, OpenApiIsServedFromTheRepository) {
  std::ofstream(srv().dir / "openapi.yaml") << "openapi: 3.1.0\n";
  auto c = srv().client();
  const auto r = c.Get("/openapi.yaml");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->body, "openapi: 3.1.0\n");
}

TEST_F(ServiceTest, MalformedJsonIs400WithAProblemDocument) {
  expect_problem(srv().client().Post("/v1/laps", "{\"track\": ", "application/json"), 400,
                 "malformed-json");
  expect_problem(srv().client().Post("/v1/laps", "[1, 2]", "application/json"), 400,
                 "malformed-json");
}

TEST_F(ServiceTest, UnknownIdsAndEndpointsAre404) {
  auto c = srv().client();
  expect_problem(c.Get("/v1/plans/0123456789abcdef"), 404, "not-found");
  expect_problem(c.Get("/v1/jobs/0123456789abcdef"), 404, "not-found");
  expect_problem(c.Get("/v1/tracks/no-such-track"), 404, "not-found");
  expect_problem(c.Get("/v1/nothing-here"), 404, "not-found");
}

TEST_F(ServiceTest, WrongMediaTypeIs415) {
  expect_problem(srv().client().Post("/v1/laps", "{\"track\": \"bahrain\"}", "text/plain"), 415,
                 "unsupported-media-type");
}

TEST_F(ServiceTest, OversizedAndChunkedBodiesAreRefusedUnread) {
  // A Content-Length above the limit is answered before a byte of the body is sent.
  auto raw =
      raw_http(srv().port,
               "POST /v1/laps HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
               "Content-Length: 9000000\r\n\r\n");
  EXPECT_EQ(status_of(raw), 413) << raw;
  EXPECT_NE(raw.find("application/problem+json"), std::string::npos);
  EXPECT_NE(raw.find("payload-too-large"), std::string::npos);
  EXPECT_NE(raw.find("Connection: close"), std::string::npos);
  raw = raw_http(srv().port,
                 "POST /v1/laps HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                 "Transfer-Encoding: chunked\r\n\r\n5\r\n{\"a\":\r\n0\r\n\r\n");
  EXPECT_EQ(status_of(raw), 411) << raw;
  EXPECT_NE(raw.find("length-required"), std::string::npos);
  // Neither Content-Length nor Transfer-Encoding: no body (RFC 9112 §6.3), not JSON here.
  raw = raw_http(
      srv().port,
      "POST /v1/laps HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n\r\n");
  EXPECT_EQ(status_of(raw), 400) << raw;
  raw = raw_http(srv().port,
                 "POST /v1/laps HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                 "Content-Length: 2\r\nContent-Length: 2\r\n\r\n{}");
  EXPECT_EQ(status_of(raw), 400) << raw;
  // Too many headers.
  std::string many = "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n";
  for (int i = 0; i < 80; ++i) many += "X-H" + std::to_string(i) + ": 1\r\n";
  raw = raw_http(srv().port, many + "\r\n");
  EXPECT_EQ(status_of(raw), 431) << raw;
  // The server is still fine.
  EXPECT_EQ(srv().client().Get("/healthz")->status, 200);
}

TEST_F(ServiceTest, FieldsOutOfRangeNameTheirJsonPathAndLimit) {
  auto r = post("/v1/laps", {{"track", "bahrain"}, {"step_m", 0.1}});
  expect_problem(r, 400, "invalid-field");
  auto doc = body_json(r);
  ASSERT_EQ(doc["errors"].size(), 1u) << doc;
  EXPECT_EQ(doc["errors"][0]["path"], "/step_m");
  EXPECT_NE(doc["errors"][0]["limit"].get<std::string>().find("0.5"), std::string::npos) << doc;

  r = post("/v1/laps", {{"track", "bahrain"}, {"compare", {{"fuel_mj", -1}}}, {"colour", 1}});
  doc = body_json(r);
  ASSERT_EQ(doc["errors"].size(), 2u) << doc;
  std::set<std::string> paths;
  for (const auto& e : doc["errors"]) paths.insert(e["path"]);
  EXPECT_TRUE(paths.count("/compare/fuel_mj")) << doc;
  EXPECT_TRUE(paths.count("/colour")) << doc;

  r = post("/v1/laps", {{"track", "bahrain"}, {"time_limit_s", 500}});
  doc = body_json(r);
  EXPECT_EQ(doc["errors"][0]["path"], "/time_limit_s") << doc;
  EXPECT_EQ(doc["errors"][0]["limit"], "0 < time_limit_s <= 120");

  // No file of the server's machine can be named.
  r = post("/v1/laps", {{"track", "/etc/passwd"}});
  expect_problem(r, 400, "invalid-field");
  EXPECT_EQ(body_json(r)["errors"][0]["path"], "/track");

  r = post("/v1/plans", {{"laps", 20}, {"fuel_kg", -1}});
  doc = body_json(r);
  EXPECT_EQ(doc["errors"][0]["path"], "/fuel_kg") << doc;
}

TEST_F(ServiceTest, ALapIsSolvedInAWorkerAndStored) {
  const json body = {{"track", "bahrain"}, {"step_m", 25}, {"samples", 40}};
  auto r = post("/v1/laps", body);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const auto lap = body_json(r);
  const auto& result = lap["result"];
  EXPECT_EQ(lap["kind"], "lap");
  EXPECT_TRUE(result["converged"].get<bool>());
  // Bahrain in the 2014-21 car: about 93 s at the nominal allocation (docs/benchmarks.md).
  const double t = result["lap_time_s"];
  EXPECT_GT(t, 85.0);
  EXPECT_LT(t, 100.0);
  EXPECT_EQ(result["trajectory"]["v_mps"].size(), 40u);
  EXPECT_TRUE(result["sensitivities"].is_object());
  // Less fuel is slower (the lap is fuel-limited: dt/dE_f < 0).
  EXPECT_LT(result["sensitivities"]["dt_dfuel_s_per_mj"].get<double>(), 0.0);

  auto lean = post("/v1/laps", {{"track", "bahrain"}, {"step_m", 25}, {"fuel_mj", 70}});
  ASSERT_EQ(lean->status, 201) << lean->body;
  EXPECT_GT(body_json(lean)["result"]["lap_time_s"].get<double>(), t);

  // The same request again: the stored lap, same id, no solve.
  const double before = solver_seconds();
  auto again = post("/v1/laps", body);
  EXPECT_EQ(again->status, 200);
  EXPECT_EQ(body_json(again)["id"], lap["id"]);
  EXPECT_EQ(solver_seconds(), before);
  auto got =
      srv().client().Get(("/v1/laps/" + lap["id"].get<std::string>() + "?samples=0").c_str());
  EXPECT_EQ(body_json(got)["result"]["trajectory"]["v_mps"].size(),
            result["track"]["samples"].get<std::size_t>());
}

TEST_F(ServiceTest, AnEqualPlanReturnsTheSameIdWithoutRecomputing) {
  const json body = {{"track", "bahrain"}, {"laps", 20}, {"fuel_kg", 40.0}};
  auto r = post("/v1/plans", body);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const auto plan = body_json(r);
  const auto& d = plan["result"];
  EXPECT_TRUE(d["ok"].get<bool>()) << d;
  // The optimal plan is never slower than the heuristic (eq. 69) on the same maps.
  EXPECT_GE(d["gain_s"].get<double>(), -1e-6);
  EXPECT_EQ(d["optimal"]["laps"].size(), 20u);
  EXPECT_EQ(plan["inputs_hash"], plan["id"]);

  const double before = solver_seconds();
  auto again = post("/v1/plans", body);
  ASSERT_EQ(again->status, 200) << again->body;
  EXPECT_EQ(body_json(again)["id"], plan["id"]);
  EXPECT_EQ(body_json(again)["result"], d);
  EXPECT_EQ(solver_seconds(), before);

  auto list = body_json(srv().client().Get("/v1/plans"));
  EXPECT_EQ(list["items"].size(), 1u);
}

// The fixture's synthetic map has the id of the shipped bahrain-default map; the server must
// serve the synthetic one (tests/support/isolated_data_dir.hpp hides data/maps), else every
// plan of these tests would run on whatever map is shipped.
TEST_F(ServiceTest, TheShippedMapsAreHiddenFromTheTests) {
  const auto ids = testing::shipped_map_ids();
  const std::string own = race_api_test::provenance("bahrain", "f1-2021", "nominal")["map_id"];
  EXPECT_NE(std::find(ids.begin(), ids.end(), own), ids.end())
      << "no shipped map has the synthetic map's id " << own << ": this check proves nothing";
  auto c = srv().client();
  EXPECT_EQ(shipped_map_shadows_own(c, srv().own_map), "");
}

TEST_F(ServiceTest, AFuelLoadThatCannotFinishIs422WithTheMinimum) {
  auto r = post("/v1/plans", {{"track", "bahrain"}, {"laps", 20}, {"fuel_kg", 20.0}});
  expect_problem(r, 422, "infeasible");
  const auto doc = body_json(r);
  EXPECT_EQ(doc["errors"][0]["path"], "/fuel_kg") << doc;
  EXPECT_EQ(doc["errors"][0]["limit"].get<std::string>().rfind(">= ", 0), 0u) << doc;
}

TEST_F(ServiceTest, AFullQueueIs503WithRetryAfter) {
  auto& q = srv().ctx().compute;
  // Two tasks hold the two workers, two more fill the queue.
  auto held = hold_compute_slots(q, 4);
  ASSERT_EQ(held.size(), 4u);
  for (const auto& t : held) ASSERT_NE(t, nullptr);
  EXPECT_EQ(q.depth(), 2u);
  auto r = post("/v1/laps", {{"track", "bahrain"}, {"step_m", 30}});
  expect_problem(r, 503, "overloaded");
  EXPECT_EQ(r->get_header_value("Retry-After"), "5");
  EXPECT_EQ(srv().client().Get("/readyz")->status, 503);
  for (auto& t : held) q.cancel(t);
  for (auto& t : held) q.wait(t);
  EXPECT_EQ(srv().client().Get("/readyz")->status, 200);
}

TEST_F(ServiceTest, AJobCanBeCancelledAndItsEventsEnd) {
  auto r = post("/v1/maps", {{"track", "bahrain"}, {"grid", tiny_grid()}, {"step_m", 40}});
  ASSERT_EQ(r->status, 202) << r->body;
  const auto answer = body_json(r);
  const std::string job_id = answer["job"]["id"];
  EXPECT_EQ(answer["job"]["kind"], "map_build");
  auto c = srv().client();
  const auto cancel = c.Post(("/v1/jobs/" + job_id + "/cancel").c_str(), "", "application/json");
  ASSERT_TRUE(cancel);
  EXPECT_EQ(cancel->status, 202) << cancel->body;
  const auto job = wait_job(
      c, job_id, [](const json& j) { return j["state"] == "cancelled"; }, 30);
  EXPECT_EQ(job["state"], "cancelled") << job;
  const auto map = body_json(c.Get(("/v1/maps/" + answer["map_id"].get<std::string>()).c_str()));
  EXPECT_EQ(map["status"], "failed");
  // A finished job cannot be cancelled again; its event stream is one "done" event.
  expect_problem(c.Post(("/v1/jobs/" + job_id + "/cancel").c_str(), "", "application/json"), 409,
                 "conflict");
  const auto events = c.Get(("/v1/jobs/" + job_id + "/events").c_str());
  ASSERT_TRUE(events);
  EXPECT_EQ(events->get_header_value("Content-Type"), "text/event-stream");
  EXPECT_EQ(events->body.rfind("event: done\ndata: ", 0), 0u) << events->body;
  const auto listed = body_json(c.Get("/v1/jobs?state=cancelled&kind=map_build"));
  EXPECT_EQ(listed["items"].size(), 1u);
  expect_problem(c.Get("/v1/jobs?state=sleeping"), 400, "invalid-field");
}

// A job cancelled while it still waits in the job queue fails its object at once, rather than
// stay "pending" for good (the runner skips finished jobs). The one job thread is held by a
// first map build, which itself waits for a compute slot while two sleep tasks hold both.
TEST_F(ServiceTest, AJobCancelledWhileQueuedFailsItsObjectAtOnce) {
  auto& q = srv().ctx().compute;
  auto held = hold_compute_slots(q, 2);
  ASSERT_EQ(held.size(), 2u);
  ASSERT_EQ(q.running(), 2u);
  auto first = post("/v1/maps", {{"track", "bahrain"}, {"grid", tiny_grid()}, {"step_m", 40}});
  ASSERT_EQ(first->status, 202) << first->body;
  auto c = srv().client();
  const std::string first_job = body_json(first)["job"]["id"];
  const auto running = wait_job(
      c, first_job, [](const json& j) { return j["state"] == "running"; }, 30);
  ASSERT_EQ(running["state"], "running") << running;
  auto second = post("/v1/maps", {{"track", "bahrain"}, {"grid", tiny_grid()}, {"step_m", 45}});
  ASSERT_EQ(second->status, 202) << second->body;
  const auto answer = body_json(second);
  const std::string job_id = answer["job"]["id"];
  EXPECT_EQ(body_json(c.Get(("/v1/jobs/" + job_id).c_str()))["state"], "queued");
  const auto cancel = c.Post(("/v1/jobs/" + job_id + "/cancel").c_str(), "", "application/json");
  ASSERT_TRUE(cancel);
  EXPECT_EQ(cancel->status, 202) << cancel->body;
  // No waiting: the answer to the cancel is the end of it.
  EXPECT_EQ(body_json(c.Get(("/v1/jobs/" + job_id).c_str()))["state"], "cancelled");
  const auto map = body_json(c.Get(("/v1/maps/" + answer["map_id"].get<std::string>()).c_str()));
  EXPECT_EQ(map["status"], "failed") << map;
  c.Post(("/v1/jobs/" + first_job + "/cancel").c_str(), "", "application/json");
  for (auto& t : held) q.cancel(t);
  for (auto& t : held) q.wait(t);
  const auto ended = wait_job(
      c, first_job, [](const json& j) { return server::job_finished(j.value("state", "")); }, 60);
  EXPECT_EQ(ended["state"], "cancelled") << ended;
}

TEST_F(ServiceTest, ASweepFindsTheBestFuelLoad) {
  auto r = post("/v1/sweeps", {{"track", "bahrain"},
                               {"laps", 20},
                               {"from_kg", 38.0},
                               {"to_kg", 44.0},
                               {"points", 4},
                               {"refine", false}});
  ASSERT_EQ(r->status, 201) << r->body;
  const auto d = body_json(r)["result"];
  ASSERT_EQ(d["points"].size(), 4u) << d;
  // The best fuel load's race time is the least of the curve.
  for (const auto& p : d["points"]) {
    if (p["race_time_s"].is_number()) {
      EXPECT_GE(p["race_time_s"].get<double>(), d["optimal_race_time_s"].get<double>() - 1e-6);
    }
  }
  const auto got =
      srv().client().Get(("/v1/sweeps/" + body_json(r)["id"].get<std::string>()).c_str());
  EXPECT_EQ(got->status, 200);
}

TEST_F(ServiceTest, AnMpcSessionAnswersEachLapWithTargetsAndAnUpdatedPlan) {
  auto r = post("/v1/mpc/sessions", {{"track", "bahrain"}, {"laps", 20}, {"fuel_kg", 40.0}});
  ASSERT_EQ(r->status, 201) << r->body;
  const std::string id = body_json(r)["id"];
  EXPECT_TRUE(body_json(r)["result"]["plan"]["ok"].get<bool>());
  // After lap 1 on plan: 1/20 of the fuel used, the battery where it started.
  const double fuel_mj = 40.0 * 43.44 / 20.0;
  r = post("/v1/mpc/sessions/" + id + "/laps",
           {{"lap", 2}, {"fuel_mj", fuel_mj}, {"battery_mj", 4.0}});
  ASSERT_EQ(r->status, 200) << r->body;
  const auto step = body_json(r);
  EXPECT_GT(step["targets"]["fuel_mj"].get<double>(), 0.0) << step;
  EXPECT_EQ(step["plan"]["laps"].size(), 19u) << step;
  const auto session = body_json(srv().client().Get(("/v1/mpc/sessions/" + id).c_str()));
  EXPECT_EQ(session["laps"].size(), 1u);
  // Two sessions of one definition are two sessions.
  auto other = post("/v1/mpc/sessions", {{"track", "bahrain"}, {"laps", 20}, {"fuel_kg", 40.0}});
  EXPECT_NE(body_json(other)["id"], id);
}

TEST_F(ServiceTest, ABatchComputesEveryItemAndNamesBadOnes) {
  auto bad = post("/v1/batches",
                  {{"items", {{{"kind", "plan"}, {"request", {{"laps", 20}, {"fuel_kg", -2}}}}}}});
  expect_problem(bad, 400, "invalid-field");
  EXPECT_EQ(body_json(bad)["errors"][0]["path"], "/items/0/request/fuel_kg") << bad->body;

  const json items = {{{"kind", "plan"}, {"request", {{"laps", 20}, {"fuel_kg", 41.0}}}},
                      {{"kind", "plan"}, {"request", {{"laps", 20}, {"fuel_kg", 20.0}}}}};
  auto r = post("/v1/batches", {{"items", items}});
  ASSERT_EQ(r->status, 202) << r->body;
  const auto answer = body_json(r);
  auto c = srv().client();
  const auto job = wait_job(
      c, answer["job"]["id"], [](const json& j) { return server::job_finished(j["state"]); }, 60);
  EXPECT_EQ(job["state"], "succeeded") << job;
  const auto batch = body_json(c.Get(answer["url"].get<std::string>().c_str()));
  ASSERT_EQ(batch["items"].size(), 2u) << batch;
  EXPECT_EQ(batch["items"][0]["state"], "succeeded");
  // 20 kg cannot finish 20 laps: that item failed with the reason, the batch did not.
  EXPECT_EQ(batch["items"][1]["state"], "failed");
  EXPECT_EQ(batch["items"][1]["error"]["status"], 422);
  const auto item = body_json(c.Get((answer["url"].get<std::string>() + "/items/0").c_str()));
  EXPECT_TRUE(item["object"]["result"]["ok"].get<bool>()) << item;
}

TEST_F(ServiceTest, ACancelledBatchRunsAgainWhenAskedAgain) {
  const json body = {
      {"items", {{{"kind", "plan"}, {"request", {{"laps", 20}, {"fuel_kg", 40.5}}}}}}};
  // The workers are busy, so the batch cannot finish before it is cancelled.
  auto& q = srv().ctx().compute;
  auto held = hold_compute_slots(q, q.workers());
  auto first = post("/v1/batches", body);
  ASSERT_EQ(first->status, 202) << first->body;
  const std::string job_id = body_json(first)["job"]["id"];
  auto c = srv().client();
  c.Post(("/v1/jobs/" + job_id + "/cancel").c_str(), "", "application/json");
  const auto cancelled = wait_job(
      c, job_id, [](const json& j) { return server::job_finished(j["state"]); }, 60);
  for (auto& t : held) q.cancel(t);
  for (auto& t : held) q.wait(t);
  ASSERT_EQ(cancelled["state"], "cancelled") << cancelled;
  auto again = post("/v1/batches", body);
  ASSERT_EQ(again->status, 202) << again->body;
  const auto answer = body_json(again);
  EXPECT_NE(answer["job"]["id"], job_id);
  EXPECT_EQ(answer["batch_id"], body_json(first)["batch_id"]);
  const auto job = wait_job(
      c, answer["job"]["id"], [](const json& j) { return server::job_finished(j["state"]); }, 60);
  EXPECT_EQ(job["state"], "succeeded") << job;
  const auto batch = body_json(c.Get(answer["url"].get<std::string>().c_str()));
  EXPECT_EQ(batch["job"]["id"], answer["job"]["id"]) << batch;
}

TEST_F(ServiceTest, PostEvaluationRunsAsAJobAndCompletesThePlan) {
  // Three laps, each re-solved by the lap solver in a worker's own worker.
  auto r = post("/v1/plans",
                {{"track", "bahrain"}, {"laps", 3}, {"fuel_kg", 6.0}, {"post_evaluate", true}});
  ASSERT_EQ(r->status, 202) << r->body;
  const auto answer = body_json(r);
  auto c = srv().client();
  const auto job = wait_job(
      c, answer["job"]["id"], [](const json& j) { return server::job_finished(j["state"]); }, 90);
  ASSERT_EQ(job["state"], "succeeded") << job;
  EXPECT_EQ(job["result_url"], answer["url"]);
  const auto plan = body_json(c.Get(answer["url"].get<std::string>().c_str()));
  EXPECT_EQ(plan["status"], "ready");
  const auto& pe = plan["result"]["post_evaluation"];
  ASSERT_TRUE(pe.is_object()) << plan;
  // The solver's race time of the optimal plan: three laps of about 93 s each.
  const double t = pe["optimal"]["race_time_s"];
  EXPECT_GT(t, 3 * 85.0);
  EXPECT_LT(t, 3 * 100.0);
}

TEST(ServiceUnits, FieldNamesBecomeJsonPointers) {
  EXPECT_EQ(server::json_pointer_of("request body: compare/fuel_mj"), "/compare/fuel_mj");
  // The readers write the pointer; nothing is rewritten afterwards.
  EXPECT_EQ(server::json_pointer_of("request body: items/2/request/events/pit_stops/0/in_lap"),
            "/items/2/request/events/pit_stops/0/in_lap");
  EXPECT_EQ(server::json_pointer_of("options.max_cpu_time_s"), "");
  EXPECT_EQ(server::json_pointer_of("step_m"), "/step_m");
  EXPECT_EQ(server::json_pointer_of("cars/f1-2021.json: cd0"), "");
}

TEST(ServiceUnits, WritesNeedTheTokenWhenOneIsSet) {
  server::ServerConfig c;
  c.token = "s3cret";
  httplib::Request req;
  req.method = "POST";
  req.headers.emplace("Content-Length", "2");
  req.headers.emplace("Content-Type", "application/json");
  auto p = server::check_request(req, c);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->status, 401);
  req.headers.emplace("Authorization", "Bearer s3cret");
  EXPECT_FALSE(server::check_request(req, c));
  httplib::Request get;
  get.method = "GET";
  EXPECT_FALSE(server::check_request(get, c));  // reads stay open
}

// Stored objects put straight into the store: listing, caching and deleting need no solve.
storage::ObjectRecord stored_record(const std::string& kind, const std::string& id,
                                    const std::string& status = "ready") {
  storage::ObjectRecord o;
  o.id = id;
  o.kind = kind;
  o.inputs_hash = id;
  o.status = status;
  o.result_json = status == "pending" ? R"({"job_id": ""})" : R"({"ok": true})";
  return o;
}

std::string hex_id(char fill, int n) {
  const std::string digits = "0123456789abcdef";
  return std::string(60, fill) + digits[(n / 16) % 16] + digits[n % 16] + "00";
}

// The HTTP conventions of the stored objects, in one server start (each costs seconds under the
// sanitizers): conditional GETs, idempotency keys, cursor pagination, DELETE, built-in maps.
TEST_F(ServiceTest, StoredObjectsFollowTheHttpConventions) {
  {
    SCOPED_TRACE("ETag, Cache-Control and 304");
    auto& store = srv().ctx().store;
    const auto ready = stored_record("sweep", hex_id('e', 1));
    ASSERT_TRUE(store.insert_object(ready));
    auto c = srv().client();
    const std::string url = "/v1/sweeps/" + ready.id;
    auto r = c.Get(url.c_str());
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->get_header_value("X-Pitwall-Cache"), "miss");
    const auto etag = r->get_header_value("ETag");
    ASSERT_EQ(etag.size(), 34u) << etag;
    EXPECT_EQ(etag.front(), '"');
    EXPECT_EQ(r->get_header_value("Cache-Control"), "public, max-age=31536000, immutable");
    // RFC 9110 §13.1.2: any listed tag, compared weakly, or "*".
    for (const std::string& tags :
         {etag, "W/" + etag, "\"other\", " + etag, "\"a,b\",W/" + etag, std::string("*")}) {
      auto n = c.Get(url.c_str(), {{"If-None-Match", tags}});
      ASSERT_TRUE(n);
      EXPECT_EQ(n->status, 304) << tags;
      EXPECT_TRUE(n->body.empty());
      EXPECT_EQ(n->get_header_value("ETag"), etag);
      EXPECT_EQ(n->get_header_value("Cache-Control"), "public, max-age=31536000, immutable");
    }
    for (const std::string& tags : {std::string("\"other\""), etag.substr(0, 10) + "\"",
                                    etag.substr(1, 32), std::string("")}) {
      EXPECT_EQ(c.Get(url.c_str(), {{"If-None-Match", tags}})->status, 200) << tags;
    }
    // The answer kept in memory is the same bytes with the same tag.
    auto cached = c.Get(url.c_str());
    EXPECT_EQ(cached->get_header_value("X-Pitwall-Cache"), "hit");
    EXPECT_EQ(cached->get_header_value("ETag"), etag);
    EXPECT_EQ(cached->body, r->body);
    EXPECT_EQ(c.Get(url.c_str(), {{"If-None-Match", etag}})->status, 304);
    // A pending object will change: revalidated every time.
    const auto pending = stored_record("sweep", hex_id('e', 2), "pending");
    ASSERT_TRUE(store.insert_object(pending));
    auto p = c.Get(("/v1/sweeps/" + pending.id).c_str());
    ASSERT_EQ(p->status, 200) << p->body;
    EXPECT_EQ(p->get_header_value("Cache-Control"), "no-cache");
    EXPECT_FALSE(p->get_header_value("ETag").empty());
  }
  {
    SCOPED_TRACE("cursor pagination");
    auto& store = srv().ctx().store;
    for (int i = 0; i < 7; ++i)
      ASSERT_TRUE(store.insert_object(stored_record("lap", hex_id('c', i))));
    auto c = srv().client();
    std::vector<std::string> seen;
    std::string next = "/v1/laps?limit=3";
    int pages = 0;
    while (!next.empty() && pages < 20) {
      auto r = c.Get(next.c_str());
      ASSERT_EQ(r->status, 200) << next << ": " << r->body;
      const auto page = body_json(r);
      EXPECT_LE(page["items"].size(), 3u);
      for (const auto& item : page["items"]) seen.push_back(item["id"]);
      if (++pages == 1) {
        // Objects created meanwhile come after the pages already read: still seen once.
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        ASSERT_TRUE(store.insert_object(stored_record("lap", hex_id('c', 99))));
      }
      next = page["next"].is_null() ? "" : page["next"].get<std::string>();
    }
    std::vector<std::string> all;
    for (const auto& o : store.list_objects("lap", 1000, 0)) all.push_back(o.id);
    EXPECT_EQ(seen, all);
    EXPECT_GE(all.size(), 8u);
    EXPECT_EQ(pages, static_cast<int>((all.size() + 2) / 3));
    // offset (deprecated) still pages; not with a cursor; a cursor is the server's own.
    const auto by_offset = body_json(c.Get("/v1/laps?limit=2&offset=2"));
    ASSERT_EQ(by_offset["items"].size(), 2u);
    EXPECT_EQ(by_offset["items"][0]["id"], all[2]);
    const auto first = body_json(c.Get("/v1/laps?limit=2"));
    const std::string cursor_link = first["next"];
    expect_problem(c.Get((cursor_link + "&offset=1").c_str()), 400, "invalid-field");
    auto bad = c.Get("/v1/laps?cursor=zz");
    expect_problem(bad, 400, "invalid-field");
    EXPECT_EQ(first_error(bad)["field"], "?cursor");

    // Jobs: newest first, the filters kept in the link.
    for (int i = 0; i < 5; ++i) {
      storage::JobRecord j;
      j.id = hex_id('b', i).substr(32);
      j.kind = "batch";
      j.state = "cancelled";
      j.object_id = hex_id('b', i);
      store.insert_job(j);
    }
    std::vector<std::string> jobs;
    next = "/v1/jobs?kind=batch&state=cancelled&limit=2";
    for (pages = 0; !next.empty() && pages < 10; ++pages) {
      const auto page = body_json(c.Get(next.c_str()));
      for (const auto& j : page["items"]) {
        EXPECT_EQ(j["state"], "cancelled");
        jobs.push_back(j["id"]);
      }
      next = page["next"].is_null() ? "" : page["next"].get<std::string>();
      if (!next.empty()) EXPECT_NE(next.find("state=cancelled&kind=batch&"), std::string::npos);
    }
    EXPECT_EQ(jobs.size(), 5u);
    std::sort(jobs.begin(), jobs.end());
    EXPECT_EQ(std::unique(jobs.begin(), jobs.end()), jobs.end());
  }
  {
    SCOPED_TRACE("Idempotency-Key");
    auto& store = srv().ctx().store;
    const auto sessions = [&] { return store.list_objects("mpc_session", 1000, 0).size(); };
    const auto before = sessions();
    const json body = {{"track", "bahrain"}, {"laps", 20}, {"fuel_kg", 40.0}};
    auto c = srv().client();
    const httplib::Headers key = {{"Idempotency-Key", "session-retry-1"}};
    auto first = c.Post("/v1/mpc/sessions", key, body.dump(), "application/json");
    ASSERT_EQ(first->status, 201) << first->body;
    auto retry = c.Post("/v1/mpc/sessions", key, body.dump(), "application/json");
    ASSERT_EQ(retry->status, 201) << retry->body;
    EXPECT_EQ(body_json(retry)["id"], body_json(first)["id"]);
    EXPECT_EQ(retry->get_header_value("Location"), first->get_header_value("Location"));
    EXPECT_EQ(retry->get_header_value("Idempotent-Replayed"), "true");
    EXPECT_EQ(sessions(), before + 1);
    // The same key with another body: 422 naming the header, nothing made.
    json other = body;
    other["fuel_kg"] = 41.0;
    auto reused = c.Post("/v1/mpc/sessions", key, other.dump(), "application/json");
    expect_problem(reused, 422, "idempotency-key-reused");
    EXPECT_EQ(first_error(reused)["field"], "Idempotency-Key");
    EXPECT_EQ(sessions(), before + 1);
    // Keys are bounded: 400 naming the header.
    for (const std::string& k : {std::string(256, 'k'), std::string("a b"), std::string("ключ")}) {
      auto bad =
          c.Post("/v1/mpc/sessions", {{"Idempotency-Key", k}}, body.dump(), "application/json");
      expect_problem(bad, 400, "invalid-field");
      EXPECT_EQ(first_error(bad)["field"], "Idempotency-Key");
    }
    EXPECT_EQ(sessions(), before + 1);
    // A request refused for its body keeps nothing under its key.
    const httplib::Headers track_key = {{"Idempotency-Key", "track-1"}};
    auto refused = c.Post("/v1/tracks", track_key, json{{"name", "k"}}.dump(), "application/json");
    expect_problem(refused, 400, "invalid-field");
    const double arc = 3.141592653589793 * 80.0;
    const json oval = {
        {"name", "idempotent-oval"},
        {"segments",
         {{{"kind", "straight"}, {"length_m", 400.0}},
          {{"kind", "arc"}, {"length_m", arc}, {"radius_m", 80.0}, {"turn", "left"}},
          {{"kind", "straight"}, {"length_m", 400.0}},
          {{"kind", "arc"}, {"length_m", arc}, {"radius_m", 80.0}, {"turn", "left"}}}}};
    const json track = {{"name", "idempotent-oval"}, {"segments", oval}};
    auto made = c.Post("/v1/tracks", track_key, track.dump(), "application/json");
    ASSERT_EQ(made->status, 201) << made->body;
    auto again = c.Post("/v1/tracks", track_key, track.dump(), "application/json");
    EXPECT_EQ(again->status, 201);
    EXPECT_EQ(again->body, made->body);
    // Without the key the equal track is found by its inputs: 200.
    EXPECT_EQ(c.Post("/v1/tracks", track.dump(), "application/json")->status, 200);
  }
  {
    SCOPED_TRACE("DELETE");
    auto& store = srv().ctx().store;
    auto c = srv().client();
    const auto plan = stored_record("plan", hex_id('d', 1));
    ASSERT_TRUE(store.insert_object(plan));
    const std::string url = "/v1/plans/" + plan.id;
    ASSERT_EQ(c.Get(url.c_str())->status, 200);  // and kept in memory
    auto gone = c.Delete(url.c_str());
    ASSERT_TRUE(gone);
    EXPECT_EQ(gone->status, 204) << gone->body;
    EXPECT_TRUE(gone->body.empty());
    expect_problem(c.Get(url.c_str()), 404, "not-found");
    expect_problem(c.Delete(url.c_str()), 404, "not-found");
    // An MPC session goes with its laps; other objects stay.
    const auto session = stored_record("mpc_session", hex_id('d', 2));
    ASSERT_TRUE(store.insert_object(session));
    storage::ChildRecord lap;
    lap.parent_id = session.id;
    lap.n = 1;
    lap.kind = "mpc_lap";
    store.put_child("mpc_laps", lap);
    const auto kept = stored_record("plan", hex_id('d', 3));
    ASSERT_TRUE(store.insert_object(kept));
    EXPECT_EQ(c.Delete(("/v1/mpc/sessions/" + session.id).c_str())->status, 204);
    EXPECT_TRUE(store.children("mpc_laps", session.id).empty());
    EXPECT_TRUE(store.find_object("plan", kept.id));
    // A running job's object: 409, nothing removed.
    const auto pending = stored_record("race_direct", hex_id('d', 4), "pending");
    ASSERT_TRUE(store.insert_object(pending));
    storage::JobRecord job;
    job.id = hex_id('d', 4).substr(32);
    job.kind = "race_direct";
    job.state = "running";
    job.object_id = pending.id;
    store.insert_job(job);
    expect_problem(c.Delete(("/v1/races/direct/" + pending.id).c_str()), 409, "conflict");
    EXPECT_TRUE(store.find_object("race_direct", pending.id));
    store.set_job_state(job.id, "cancelled");
    EXPECT_EQ(c.Delete(("/v1/races/direct/" + pending.id).c_str())->status, 204);
    EXPECT_EQ(store.integrity_check(), "ok");
  }
  {
    SCOPED_TRACE("built-in maps listed");
    // A shipped map of another track (the fixture's data folder ships none: a Bahrain one would
    // shadow the tests' own), removed at the end.
    const auto maps = fs::path(std::getenv("PITWALL_DATA_DIR")) / "maps";
    ASSERT_FALSE(fs::exists(maps));
    fs::create_directories(maps);
    const std::shared_ptr<void> cleanup(nullptr, [&](void*) { fs::remove_all(maps); });
    const auto prov = race_api_test::provenance("spa", "f1-2021", "nominal");
    race_api_test::write_map(maps, "spa-default", prov);
    const std::string id = prov["map_id"];
    auto c = srv().client();
    const auto list = body_json(c.Get("/v1/maps"));
    json found;
    for (const auto& item : list["items"]) {
      if (item["id"] == id)
        found = item;
      else
        EXPECT_EQ(item["builtin"], false) << item;
    }
    ASSERT_TRUE(found.is_object()) << list;
    EXPECT_EQ(found["builtin"], true);
    EXPECT_EQ(found["name"], "spa-default");
    EXPECT_TRUE(found["request"].is_null());
    EXPECT_EQ(found["status"], "ready");
    EXPECT_EQ(found["url"], "/v1/maps/" + id);
    auto got = c.Get(("/v1/maps/" + id).c_str());
    ASSERT_EQ(got->status, 200) << got->body;
    EXPECT_EQ(body_json(got)["builtin"], true);
    EXPECT_EQ(got->get_header_value("Cache-Control"), "public, max-age=31536000, immutable");
    EXPECT_EQ(c.Get(("/v1/maps/" + id + "/download").c_str())->status, 200);
    expect_problem(c.Delete(("/v1/maps/" + id).c_str()), 403, "builtin");
    // Built-ins are on the first page only, not counted in the limit.
    const auto later = body_json(c.Get("/v1/maps?offset=1"));
    for (const auto& item : later["items"]) EXPECT_NE(item["id"], id);
  }
}

}  // namespace
}  // namespace pitwall::server_test
