// The lap use case (api/lap_use_case) and `pitwall lap`: report contents, request validation,
// and the CLI's formats and exit codes.
#include <array>
#include <cstdio>
#include <memory>

#include <gtest/gtest.h>

#include "api/lap_use_case.hpp"
#include "engine/model/error.hpp"
#include "tests/support/run_cli.hpp"

namespace pitwall {
namespace {

using nlohmann::json;

const std::string kSakhir = std::string(PITWALL_SHARED_DIR) + "/tracks/racelines/Sakhir.csv";

std::vector<engine::FieldProblem> problems_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const engine::InputError& e) {
    return e.problems();
  }
  return {};
}

api::LapRequest sakhir_request() {
  api::LapRequest req;
  req.track = kSakhir;
  req.car = "f1-2021-public";
  req.method = "qss";
  return req;
}

TEST(LapUseCase, ReportCarriesTheLapWithUnitKeys) {
  const api::Report report = api::run_lap(sakhir_request());
  const json& d = report.document;
  EXPECT_EQ(d["method"], "qss");
  EXPECT_EQ(d["car"], "f1-2021-public");
  EXPECT_EQ(d["regulations"], "f1-2014-2021");
  EXPECT_DOUBLE_EQ(d["mass_kg"].get<double>(), 807.0);  // 752 + 110 / 2
  EXPECT_GT(d["lap_time_s"].get<double>(), 85.0);
  EXPECT_NEAR(d["top_speed_kph"].get<double>(), 3.6 * d["top_speed_mps"].get<double>(), 1e-9);
  EXPECT_NEAR(d["fuel_kg"].get<double>() * 43.44, d["fuel_mj"].get<double>(), 1e-9);
  for (const char* key :
       {"es_to_k_mj", "k_to_es_mj", "mgu_h_mj", "battery_delta_mj", "average_speed_kph"}) {
    EXPECT_TRUE(d.contains(key)) << key;
  }
  const std::size_t n = d["track"]["samples"].get<std::size_t>();
  for (const char* key : {"s_m", "v_mps", "t_s", "p_f_w", "p_k_w", "p_h_w", "p_brake_w"}) {
    EXPECT_EQ(d["trajectory"][key].size(), n) << key;
  }
  ASSERT_FALSE(d["corners"].empty());
  EXPECT_TRUE(d["corners"][0].contains("v_kph"));
  // Tables: summary and corners; the trajectory only when asked for.
  ASSERT_EQ(report.tables.size(), 2u);
  EXPECT_EQ(report.tables[1].title, "corners");
  EXPECT_EQ(report.tables[1].rows.size(), d["corners"].size());
  auto req = sakhir_request();
  req.trajectory_table = true;
  const auto with_trajectory = api::run_lap(req);
  ASSERT_EQ(with_trajectory.tables.size(), 3u);
  EXPECT_EQ(with_trajectory.tables[2].rows.size(), n);
  // Unlimited energy exceeds the 4 MJ deploy limit: the report says so.
  bool noted = false;
  for (const auto& note : report.notes) noted |= note.find("per-lap limit") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(LapUseCase, BadRequestsNameTheirField) {
  auto req = sakhir_request();
  req.method = "magic";
  req.step_m = 0.0;
  auto problems = problems_of([&] { api::run_lap(req); });
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0].field, "method");
  EXPECT_EQ(problems[0].limit, "nlp | qss");
  EXPECT_EQ(problems[1].field, "step_m");

  req = sakhir_request();
  req.mass_kg = 700.0;  // lighter than the empty car
  problems = problems_of([&] { api::run_lap(req); });
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].field, "mass_kg");
  EXPECT_EQ(problems[0].limit, "752 <= mass_kg <= 862");

  req = sakhir_request();
  req.regulations = "f1-2026";  // the 2021 car is below the 2026 minimum mass (and more)
  problems = problems_of([&] { api::run_lap(req); });
  ASSERT_GE(problems.size(), 1u);
  EXPECT_NE(problems[0].field.find("f1-2021-public.json: mass_car_kg"), std::string::npos);
  EXPECT_NE(problems[0].message.find("f1-2026"), std::string::npos);
}

TEST(LapUseCase, RequestBodiesAreStrict) {
  const json body = {{"track", kSakhir},
                     {"car", "f1-2021-public"},
                     {"mass_kg", 780},
                     {"step_m", 5},
                     {"trajectory_table", true}};
  const auto req = api::lap_request_from_json(body, "body");
  EXPECT_EQ(req.track, kSakhir);
  EXPECT_EQ(req.car, "f1-2021-public");
  EXPECT_DOUBLE_EQ(*req.mass_kg, 780.0);
  EXPECT_TRUE(req.trajectory_table);
  EXPECT_EQ(req.fields.track, "body: track");

  const json bad = {{"car", {{"name", "x"}}}, {"step_m", "5"}, {"speed", 3}, {"mass_kg", -1}};
  const auto problems = problems_of([&] { api::lap_request_from_json(bad, "body"); });
  auto has = [&](const std::string& field) {
    for (const auto& p : problems) {
      if (p.field == field) return true;
    }
    return false;
  };
  EXPECT_TRUE(has("body: track"));            // missing
  EXPECT_TRUE(has("body: step_m"));           // wrong type
  EXPECT_TRUE(has("body: speed"));            // unknown
  EXPECT_TRUE(has("body: mass_kg"));          // out of range
  EXPECT_TRUE(has("body: car/mass_car_kg"));  // inline car, checked as strictly as a file
}

using testing::run_cli;

TEST(LapCli, FormatsAndExitCodes) {
  const std::string base = "lap --method qss --car f1-2021-public --track " + kSakhir;
  auto r = run_cli(base + " --format json");
  ASSERT_EQ(r.code, 0) << r.out;
  const json d = json::parse(r.out);
  EXPECT_GT(d["lap_time_s"].get<double>(), 85.0);

  r = run_cli(base + " --format csv");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.rfind("quantity,value\nlap_time_s,", 0), 0u) << r.out.substr(0, 200);
  r = run_cli(base + " --format csv --table corners");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.rfind("corner,s_m,v_kph,v_mps\n1,", 0), 0u) << r.out.substr(0, 200);

  r = run_cli(base);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("lap_time_s"), std::string::npos);
  EXPECT_EQ(r.out.find("trajectory"), std::string::npos);

  r = run_cli("lap --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--mass-kg"), std::string::npos);

  for (const std::string& bad :
       {std::string("lap"), base + " --mass-kg heavy", base + " --method nlp2",
        base + " --car nonesuch", base + " --format xml", base + " --step-m 500"}) {
    r = run_cli(bad);
    EXPECT_NE(r.code, 0) << bad;
    EXPECT_NE(r.out.find("invalid input"), std::string::npos) << bad << "\n" << r.out;
  }
}

}  // namespace
}  // namespace pitwall
