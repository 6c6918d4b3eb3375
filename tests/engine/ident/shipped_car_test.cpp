// The shipped default car against the telemetry it was identified from: `car check` (check_car)
// at the conditions its provenance records must reproduce the metrics its fit recorded. It fails
// when the car file, the fit's comparison or the lap solver change without a refit
// (docs/car-fit.md, "Refitting the default car").
#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "api/car_io.hpp"
#include "api/content_hash.hpp"
#include "api/telemetry_io.hpp"
#include "api/track_io.hpp"
#include "engine/ident/car_fit.hpp"

namespace pitwall {
namespace {

TEST(ShippedCar, DefaultCarReproducesItsRecordedFitMetrics) {
  const std::string car_path = std::string(PITWALL_SOURCE_DIR) + "/data/cars/f1-2021.json";
  const auto doc = nlohmann::json::parse(std::ifstream(car_path));
  const nlohmann::json provenance = api::car_provenance(doc);
  ASSERT_TRUE(provenance.is_object()) << "the default car has no provenance: refit it";
  ASSERT_EQ(provenance.at("telemetry").size(), 1u);
  const auto& telemetry = provenance.at("telemetry").at(0);
  const std::string name = telemetry.at("file").get<std::string>();
  const api::Telemetry t =
      api::read_telemetry_file(std::string(PITWALL_SHARED_DIR) + "/telemetry/" + name, "telemetry");
  EXPECT_EQ(t.sha256, telemetry.at("sha256").get<std::string>()) << "the shared telemetry changed";

  const auto& line = provenance.at("line");
  const std::string line_path = std::string(PITWALL_SHARED_DIR) + "/tracks/racelines/" +
                                line.at("name").get<std::string>() + ".csv";
  engine::ident::CarFitProblem problem;
  problem.track = api::resolve_track(line_path, 5.0, "track");
  problem.start_car = api::resolve_car(car_path, "car");
  problem.rules = api::resolve_regulations(
      provenance.at("regulations").at("name").get<std::string>(), "regulations");
  const auto& c = provenance.at("conditions").at(0);
  problem.laps.push_back({t.lap,
                          {c.at("mass_kg").get<double>(), c.at("battery_mj").get<double>() * 1e6,
                           c.at("battery_init_mj").get<double>() * 1e6}});

  const engine::ident::CarCheckResult r = engine::ident::check_car(problem);
  ASSERT_EQ(r.status, engine::ident::CarFitStatus::kConverged) << r.reason;
  const auto& m = r.comparison.at(0);
  const auto& recorded = provenance.at("metrics").at("fitted");
  // The lap solver converges to 1e-6; the shift search to a few millimetres: the figures agree
  // to far better than the fit's own uncertainty, so any drift means the car or the code moved.
  EXPECT_NEAR(m.speed_rms_mps * 3.6, recorded.at("speed_rms_kph").get<double>(), 0.02);
  EXPECT_NEAR(m.speed_bias_mps * 3.6, recorded.at("speed_bias_kph").get<double>(), 0.02);
  EXPECT_NEAR(std::abs(m.lap_time_model_s - m.lap_time_measured_s),
              recorded.at("lap_time_abs_error_s").get<double>(), 2e-3);
  double corner_error = 0.0;
  for (const auto& k : m.corners) corner_error += std::abs(k.model_mps - k.measured_mps) * 3.6;
  corner_error /= static_cast<double>(m.corners.size());
  EXPECT_NEAR(corner_error, recorded.at("corner_minimum_abs_error_kph").get<double>(), 0.05);
}

}  // namespace
}  // namespace pitwall
