#include "api/table_view.hpp"

#include <gtest/gtest.h>

namespace pitwall::api {
namespace {

using nlohmann::json;

const json kDocument = {
    {"optimal",
     {{"race_time_s", 5360.5},
      {"laps", {{{"lap", 1}, {"fuel_mj", 80.5}}, {{"lap", 2}, {"fuel_mj", 81.25}}}}}},
    {"heuristic", {{"race_time_s", 5362.0}}}};

TEST(TableView, PerRowColumnsReadTheIndexedElementOfTheDocument) {
  const Table t = array_view("laps", kDocument, "/optimal/laps",
                             {{"lap", at("/optimal/laps/{i}/lap")},
                              {"fuel_mj", at("/optimal/laps/{i}/fuel_mj")},
                              {"source", text("map")}});
  EXPECT_EQ(t.title, "laps");
  ASSERT_EQ(t.columns, (std::vector<std::string>{"lap", "fuel_mj", "source"}));
  ASSERT_EQ(t.rows.size(), 2U);
  EXPECT_EQ(t.rows[0], (std::vector<json>{1, 80.5, "map"}));
  EXPECT_EQ(t.rows[1], (std::vector<json>{2, 81.25, "map"}));
}

TEST(TableView, APointerThatDoesNotResolveGivesNull) {
  const Table t =
      per_row_view("laps", kDocument, 2, {{"post_s", at("/post_evaluation/laps/{i}/lap_time_s")}});
  ASSERT_EQ(t.rows.size(), 2U);
  EXPECT_TRUE(t.rows[0][0].is_null());
  EXPECT_TRUE(t.rows[1][0].is_null());
  EXPECT_TRUE(array_view("none", kDocument, "/missing", {{"x", at("/x")}}).rows.empty());
  EXPECT_TRUE(
      array_view("scalar", kDocument, "/optimal/race_time_s", {{"x", at("/x")}}).rows.empty());
}

TEST(TableView, SummaryRowsMixLabelsAndDocumentValues) {
  const Table t =
      rows_view("summary", kDocument, {"quantity", "optimal", "heuristic"},
                {{text("race_time_s"), at("/optimal/race_time_s"), at("/heuristic/race_time_s")}});
  ASSERT_EQ(t.rows.size(), 1U);
  EXPECT_EQ(t.rows[0], (std::vector<json>{"race_time_s", 5360.5, 5362.0}));
}

TEST(TableView, AMalformedPointerIsAnErrorNotAnEmptyCell) {
  EXPECT_THROW(cell_value(kDocument, at("optimal/race_time_s"), 0), json::parse_error);
}

}  // namespace
}  // namespace pitwall::api
