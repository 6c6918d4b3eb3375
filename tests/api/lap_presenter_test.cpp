// The lap report's tables are views of its document (api/lap_presenter.hpp): every cell of
// every table is the document's value at the cell's pointer, or a label.
#include <string>

#include <gtest/gtest.h>

#include "api/lap_use_case.hpp"

namespace pitwall {
namespace {

using nlohmann::json;

std::string with_index(std::string pointer, std::size_t row) {
  for (auto at = pointer.find("{i}"); at != std::string::npos; at = pointer.find("{i}"))
    pointer.replace(at, 3, std::to_string(row));
  return pointer;
}

// Each table of `report` is its view: the same title, columns and rows, and each cell that is
// not a label is the document's value at a pointer that resolves in the document.
void expect_tables_view_the_document(const api::Report& report, bool trajectory_table) {
  const json& d = report.document;
  const auto views = api::lap_table_views(d, trajectory_table);
  ASSERT_EQ(report.tables.size(), views.size());
  for (std::size_t t = 0; t < views.size(); ++t) {
    const api::Table& table = report.tables[t];
    const api::LapTableView& view = views[t];
    EXPECT_EQ(table.title, view.title);
    EXPECT_EQ(table.columns, view.columns);
    ASSERT_EQ(table.rows.size(), view.rows.size()) << table.title;
    EXPECT_FALSE(table.rows.empty()) << table.title;
    for (std::size_t r = 0; r < view.rows.size(); ++r) {
      ASSERT_EQ(table.rows[r].size(), table.columns.size()) << table.title << " row " << r;
      for (std::size_t c = 0; c < view.rows[r].size(); ++c) {
        const api::Cell& cell = view.rows[r][c];
        const std::string where = table.title + " row " + std::to_string(r) + " column " +
                                  table.columns[c] + " " + cell.pointer;
        if (cell.pointer.empty()) {
          // Labels: the quantity's name, the free-fuel allocation, the delta row's empty cell.
          EXPECT_TRUE(cell.literal.is_string() || cell.literal.is_null()) << where;
          EXPECT_EQ(table.rows[r][c], cell.literal) << where;
          continue;
        }
        const json::json_pointer pointer(with_index(cell.pointer, r));
        ASSERT_TRUE(d.contains(pointer) || cell.pointer.find("/sensitivities/") == 0 ||
                    cell.pointer.find("/compare/sensitivities/") == 0)
            << where << " is not in the document";
        EXPECT_EQ(table.rows[r][c], d.contains(pointer) ? d.at(pointer) : json()) << where;
      }
    }
  }
}

TEST(LapPresenter, EveryQssTableCellIsTheDocumentsValue) {
  api::LapRequest req;
  req.track = "bahrain";
  req.method = "qss";
  req.trajectory_table = true;
  const api::Report report = api::run_lap(req);
  expect_tables_view_the_document(report, true);
  // The table's quantities that were not in the document before are now.
  EXPECT_TRUE(report.document.at("min_corner_speed_kph").is_number());
  EXPECT_EQ(report.document.at("trajectory").at("v_kph").size(),
            report.document.at("trajectory").at("v_mps").size());
}

TEST(LapPresenter, EveryNlpTableCellIsTheDocumentsValue) {
  api::LapRequest req;
  req.track = "bahrain";
  req.step_m = 20.0;
  req.trajectory_table = true;
  api::LapParameters compare;
  compare.fuel_free = true;
  req.compare = compare;
  const api::LapResult result = api::compute_lap(req);
  ASSERT_TRUE(result.nlp.has_value());
  ASSERT_TRUE(result.nlp->lap.solution.converged());
  const api::Report report = api::present_lap(result);
  expect_tables_view_the_document(report, true);

  const json& d = report.document;
  const api::Table& summary = report.tables.at(0);
  ASSERT_EQ(summary.columns, (std::vector<std::string>{"quantity", "lap", "compare"}));
  // The free-fuel compare lap: the document says "free", the table its label.
  EXPECT_EQ(d.at("compare").at("parameters").at("fuel_mj"), api::kFreeFuel);
  EXPECT_EQ(summary.rows.at(5).at(0), "fuel_allocation_mj");
  EXPECT_EQ(summary.rows.at(5).at(2), api::kFreeFuelLabel);
  EXPECT_EQ(summary.rows.back().at(0), "delta_lap_time_s");
  EXPECT_EQ(summary.rows.back().at(2), d.at("compare").at("delta_lap_time_s"));
  // The trajectory table in its units, from the document's trajectory.
  const json& trajectory = d.at("trajectory");
  ASSERT_EQ(trajectory.at("p_f_kw").size(), trajectory.at("p_f_w").size());
  EXPECT_DOUBLE_EQ(trajectory.at("p_f_kw").at(3).get<double>(),
                   trajectory.at("p_f_w").at(3).get<double>() * 1e-3);
  EXPECT_DOUBLE_EQ(result.nlp->lap.solution.lap_time_s, d.at("lap_time_s").get<double>());
}

TEST(LapPresenter, WithoutTheTrajectoryTableTheDocumentIsSiOnly) {
  api::LapRequest req;
  req.track = "bahrain";
  req.method = "qss";
  const api::Report report = api::run_lap(req);
  expect_tables_view_the_document(report, false);
  EXPECT_FALSE(report.document.at("trajectory").contains("v_kph"));
  EXPECT_EQ(report.tables.size(), 2u);
}

}  // namespace
}  // namespace pitwall
