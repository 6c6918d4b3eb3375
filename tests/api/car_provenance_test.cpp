// Car files may carry a `provenance` object (written by `pitwall car fit`): the strict loader
// accepts it, car_provenance() keeps it, and to_json / car_from_json still round-trip the car.
#include <gtest/gtest.h>

#include <filesystem>

#include "api/car_io.hpp"
#include "api/json_fields.hpp"
#include "engine/model/error.hpp"

namespace pitwall::api {
namespace {

using nlohmann::json;

// The public-figures car: a car file without provenance.
json shipped_car() {
  return read_json_file(std::filesystem::path(PITWALL_SOURCE_DIR) / "data/cars/f1-2021-public.json",
                        "car");
}

TEST(CarProvenance, RoundTripsThroughTheCarFile) {
  const engine::Car car = car_from_json(shipped_car(), "f1-2021-public.json");
  const json provenance{{"format", "pitwall-car-fit/1"},
                        {"telemetry", {{{"file", "lap56.csv"}, {"sha256", "ab12"}}}},
                        {"parameters", {{{"name", "c1"}, {"start", 2.68}, {"fitted", 2.9}}}}};
  const json doc = to_json(car, provenance);
  EXPECT_EQ(car_provenance(doc), provenance);
  const engine::Car back = car_from_json(doc, "fitted.json");
  EXPECT_EQ(to_json(back), to_json(car));
  EXPECT_EQ(to_json(back, car_provenance(doc)), doc);
}

TEST(CarProvenance, IsOptionalAndAbsentMeansNull) {
  const json doc = shipped_car();
  EXPECT_TRUE(car_provenance(doc).is_null());
  // The identified default car carries its fit's.
  const json fitted =
      read_json_file(std::filesystem::path(PITWALL_SOURCE_DIR) / "data/cars/f1-2021.json", "car");
  EXPECT_EQ(car_provenance(fitted).at("format"), "pitwall-car-fit/1");
  EXPECT_FALSE(to_json(car_from_json(doc, "f1-2021-public.json"), nullptr).contains("provenance"));
}

TEST(CarProvenance, MustBeAnObjectAndOtherUnknownKeysStayErrors) {
  json doc = shipped_car();
  doc["provenance"] = "from telemetry";
  try {
    car_from_json(doc, "car.json");
    FAIL() << "a string provenance was accepted";
  } catch (const engine::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("car.json: provenance: must be a JSON object"),
              std::string::npos)
        << e.what();
  }
  doc = shipped_car();
  doc["provenence"] = json::object();
  EXPECT_THROW(car_from_json(doc, "car.json"), engine::InputError);
}

}  // namespace
}  // namespace pitwall::api
