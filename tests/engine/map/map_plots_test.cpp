// api/map_plots: the cross-sections of Figs. 7-10 are written as SVG files with one series per
// fitted line and per data line, every plotted fit value is the map's own evaluation at the
// plotted inputs, and the markers are exactly the stored points of the cross-section.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "api/map_json.hpp"
#include "api/map_plots.hpp"
#include "api/map_use_cases.hpp"
#include "engine/model/error.hpp"
#include "fit_support.hpp"
#include "tests/support/text.hpp"

namespace pitwall {
namespace {

using testing::count_occurrences;

namespace fs = std::filesystem;
using engine::test::noisy_fit;
using engine::test::noisy_points;

// The synthetic map as an artifact on disk: <dir>/synthetic.json and its .points.csv, written
// in the format fit_map writes.
class MapPlotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pitwall-map-plots-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "synthetic.json")
        << api::map_to_json(noisy_fit().map,
                            {{"map_id", "0123456789abcdef"}, {"track", {{"name", "synthetic"}}}})
               .dump(1);
    std::ofstream csv(dir_ / "synthetic.points.csv");
    csv << "dataset,fuel_j,battery_delta_j,mass_kg,battery_init_j,lap_time_s,ok\n";
    for (const auto& p : noisy_points()) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "%s,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n",
                    p.nominal ? "nominal" : "battery", p.fuel_j, p.battery_delta_j, p.mass_kg,
                    p.battery_init_j, p.lap_time_s, p.ok ? 1 : 0);
      csv << buf;
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// Expected series per figure for fit_support's grid: 7 ΔE_b values (5 plotted in Fig. 7),
// 5 masses (750 kg the middle), 26 fuel values (5 plotted in Fig. 9), 7 ΔE_b slices of battery
// data. Every plotted line lies on data, so each has a marker series.
TEST_F(MapPlotTest, WritesFourSvgFilesWithTheExpectedSeries) {
  const auto map = api::resolve_map((dir_ / "synthetic.json").string(), "map");
  api::MapPlotRequest req;
  req.out_dir = (dir_ / "plots").string();
  const auto report = api::plot_map(map, req);
  EXPECT_DOUBLE_EQ(report.document["mass_kg"].get<double>(), 750.0);
  EXPECT_DOUBLE_EQ(report.document["battery_delta_mj"].get<double>(), 0.0);
  const auto& files = report.document["files"];
  ASSERT_EQ(files.size(), 4u);
  const std::vector<std::pair<std::string, std::size_t>> expected = {
      {"synthetic-fig7-fuel.svg", 10},
      {"synthetic-fig8-branches.svg", 4},  // N1, N2, max, data
      {"synthetic-fig9-mass.svg", 10},
      {"synthetic-fig10-battery.svg", 14}};
  for (std::size_t i = 0; i < 4; ++i) {
    const fs::path path = files[i]["file"].get<std::string>();
    EXPECT_EQ(path.filename().string(), expected[i].first);
    ASSERT_TRUE(fs::is_regular_file(path)) << path;
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    const std::string svg = text.str();
    EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
    EXPECT_NE(svg.rfind("</svg>"), std::string::npos);
    EXPECT_EQ(count_occurrences(svg, "<g"), count_occurrences(svg, "</g>"))
        << path;  // balanced groups
    EXPECT_EQ(count_occurrences(svg, "<g class=\"series\""), expected[i].second) << path;
    EXPECT_EQ(files[i]["series"].get<std::size_t>(), expected[i].second);
  }
  EXPECT_EQ(report.notes.size(), 4u);  // the four files, no warning: the default line has data
}

TEST_F(MapPlotTest, FittedLinesAreMapEvaluationsAtThePlottedInputs) {
  const auto& map = noisy_fit().map;
  const auto inputs = api::resolve_plot_inputs(map, noisy_points(), {});
  const auto figures = api::map_figures(map, noisy_points(), inputs, "t");
  ASSERT_EQ(figures.size(), 4u);
  std::size_t lines = 0;
  for (const auto& fig : figures) {
    for (const auto& l : fig.lines) {
      const auto& s = fig.chart.panels.at(l.panel).series.at(l.series);
      ASSERT_EQ(s.y.size(), l.inputs.size());
      ASSERT_TRUE(s.line);
      ++lines;
      for (std::size_t i = 0; i < s.y.size(); ++i) {
        const auto e = engine::evaluate_map(map, l.inputs[i]);
        const double want = l.piece == api::MapPiece::kN1                  ? e.n1.value
                            : l.piece == api::MapPiece::kN2                ? e.n2.value
                            : l.piece == api::MapPiece::kBatteryCorrection ? e.battery_correction_s
                                                                           : e.nominal.value;
        EXPECT_EQ(s.y[i], want) << fig.name << " " << s.label << " sample " << i;
        // x is the input the figure varies; the others are held at the cross-section's values.
        const auto& q = l.inputs[i];
        if (fig.figure == "7" || fig.figure == "8") {
          EXPECT_DOUBLE_EQ(s.x[i], q.fuel_j * 1e-6);
          EXPECT_EQ(q.mass_kg, inputs.mass_kg);
        } else if (fig.figure == "9") {
          EXPECT_DOUBLE_EQ(s.x[i], q.mass_kg);
          EXPECT_EQ(q.battery_delta_j, inputs.battery_delta_j);
        } else {
          EXPECT_DOUBLE_EQ(s.x[i], q.battery_init_j * 1e-6);
        }
        if (fig.figure == "8") {
          EXPECT_EQ(q.battery_delta_j, inputs.battery_delta_j);
        }
      }
    }
  }
  EXPECT_EQ(lines, 5u + 3u + 5u + 7u);
  // Fig. 8: T_nom is the max of the two branches, and N2 wins somewhere (the kink is plotted).
  const auto& f8 = figures[1];
  const auto& n1 = f8.chart.panels[0].series[0].y;
  const auto& n2 = f8.chart.panels[0].series[1].y;
  const auto& t = f8.chart.panels[0].series[2].y;
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_EQ(t[i], std::max(n1[i], n2[i]));
  EXPECT_FALSE(f8.chart.bands.empty());
  EXPECT_GT(f8.chart.bands.front().x0, f8.chart.panels[0].series[0].x.front());
}

TEST_F(MapPlotTest, MarkersAreTheStoredPointsOfTheCrossSection) {
  const auto& map = noisy_fit().map;
  const auto inputs = api::resolve_plot_inputs(map, noisy_points(), {});
  const auto figures = api::map_figures(map, noisy_points(), inputs, "t");
  std::vector<std::pair<double, double>> want;
  for (const auto& p : noisy_points()) {
    if (p.ok && p.nominal && p.battery_delta_j == 0.0 && p.mass_kg == inputs.mass_kg)
      want.emplace_back(p.fuel_j * 1e-6, p.lap_time_s);
  }
  ASSERT_GE(want.size(), 19u);  // 13 + 13 fuel values, 7 in both
  const auto& data = figures[1].chart.panels[0].series.at(3);
  ASSERT_TRUE(data.markers);
  ASSERT_FALSE(data.line);
  ASSERT_EQ(data.x.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(data.x[i], want[i].first);
    EXPECT_EQ(data.y[i], want[i].second);
  }
  // Fig. 10 shows every ok battery-limit point once (7 slices, one panel).
  const auto& f10 = figures[3].chart.panels[0];
  std::size_t markers = 0;
  for (const auto& s : f10.series) markers += s.line ? 0 : s.x.size();
  std::size_t battery_ok = 0;
  for (const auto& p : noisy_points()) battery_ok += p.ok && !p.nominal ? 1 : 0;
  EXPECT_EQ(markers, battery_ok);
}

TEST_F(MapPlotTest, InputsOutsideTheMapAreRefusedNamingTheField) {
  const auto& map = noisy_fit().map;
  api::MapPlotOptions o;
  o.mass_kg = 900.0;
  o.battery_delta_j = -9e6;
  try {
    api::resolve_plot_inputs(map, noisy_points(), o);
    FAIL() << "accepted a mass outside the map";
  } catch (const engine::InputError& e) {
    ASSERT_EQ(e.problems().size(), 2u);
    EXPECT_EQ(e.problems()[0].field, "mass_kg");
    EXPECT_NE(e.problems()[0].limit.find("800.0"), std::string::npos) << e.problems()[0].limit;
    EXPECT_EQ(e.problems()[1].field, "battery_delta_mj");
  }
  // A mass inside the range but off the data grid is plotted, with a note and without markers.
  o = {};
  o.mass_kg = 712.0;
  const auto in = api::resolve_plot_inputs(map, noisy_points(), o);
  ASSERT_EQ(in.notes.size(), 1u);
  const auto figures = api::map_figures(map, noisy_points(), in, "t");
  EXPECT_EQ(figures[1].chart.panels[0].series.size(), 3u);
}

}  // namespace
}  // namespace pitwall
