// POST /v1/cars/fits end to end: bad input is a 400 naming the JSON pointer and the limit
// before any job exists; a fit (QSS refinement only, "nlp": false, ~2 s) runs as a durable job
// in a worker process, reports progress, and its stored result is the use case's report with
// the fitted car and its provenance; the same request finds the stored fit.
// First: it includes Eigen before httplib.h (see there).
#include "tests/server/server_support.hpp"

#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

namespace pitwall::server_test {
namespace {

TEST(CarFitJob, BadInputIs400WithThePointerAndNoJob) {
  TestServer srv("car-fit-bad");
  auto c = srv.client();
  json body = car_fit_body();
  body["laps"][0]["mass_kg"] = 700;
  body["laps"][0]["telemetry_csv"] = "Time,Distance\n0.0,1.0\n";
  const auto r = c.Post("/v1/cars/fits", body.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
  const auto doc = json::parse(r->body);
  std::set<std::string> paths;
  for (const auto& e : doc["errors"]) paths.insert(e["path"].get<std::string>());
  EXPECT_TRUE(paths.count("/laps/0/mass_kg")) << r->body;
  EXPECT_TRUE(paths.count("/laps/0/telemetry_csv")) << r->body;
  EXPECT_NE(r->body.find("column Speed"), std::string::npos) << r->body;
  // A server file path is refused: the client cannot know the server's files.
  body = car_fit_body();
  body["car"] = "/etc/passwd";
  const auto p = c.Post("/v1/cars/fits", body.dump(), "application/json");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->status, 400);
  EXPECT_NE(p->body.find("is a file path"), std::string::npos) << p->body;
  EXPECT_TRUE(json::parse(c.Get("/v1/jobs?kind=car_fit")->body)["items"].empty());
}

TEST(CarFitJob, FitRunsAsAJobAndStoresTheReportWithTheCar) {
  TestServer srv("car-fit-job");
  auto c = srv.client();
  const auto r = c.Post("/v1/cars/fits", car_fit_body().dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const auto answer = json::parse(r->body);
  EXPECT_EQ(answer["job"]["kind"], "car_fit");
  const std::string id = answer["fit_id"];
  const std::string url = answer["url"];
  EXPECT_EQ(r->get_header_value("Location"), url);
  json fit;
  for (int i = 0; i < 600; ++i) {
    fit = json::parse(c.Get(url.c_str())->body);
    if (fit["status"] != "pending") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ASSERT_EQ(fit["status"], "ready") << fit.dump().substr(0, 2000);
  const auto& result = fit["result"];
  EXPECT_EQ(result["kind"], "car_fit");
  EXPECT_TRUE(result["converged"].get<bool>());
  // The fitted car is a car document: POSTed back to /v1/cars it is accepted as it is.
  const auto car = c.Post("/v1/cars", result["car"].dump(), "application/json");
  ASSERT_TRUE(car);
  EXPECT_TRUE(car->status == 201 || car->status == 200) << car->body;
  const auto& provenance = result["car"]["provenance"];
  EXPECT_EQ(provenance["telemetry"][0]["file"], "lap56");
  EXPECT_EQ(provenance["telemetry"][0]["samples"], 383);
  EXPECT_EQ(provenance["line"]["name"], "bahrain");
  EXPECT_EQ(provenance["conditions"][0]["mass_kg"], 760.0);
  EXPECT_FALSE(provenance["parameters"].empty());
  EXPECT_EQ(result["laps"][0]["fitted"]["lap_time_measured_s"], 92.09);
  const auto job =
      json::parse(c.Get(("/v1/jobs/" + answer["job"]["id"].get<std::string>()).c_str())->body);
  EXPECT_EQ(job["state"], "succeeded");
  EXPECT_EQ(job["result_url"], url);
  EXPECT_EQ(job["done"], job["total"]);
  // The same request finds the stored fit.
  const auto again = c.Post("/v1/cars/fits", car_fit_body().dump(), "application/json");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 200);
  EXPECT_EQ(json::parse(again->body)["id"], id);
}

}  // namespace
}  // namespace pitwall::server_test
