// The SVG line-chart writer (api/svg_plot): well-formed XML, one group per panel and series,
// bands, legends and labels, and named errors for malformed charts.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "api/svg_plot.hpp"
#include "engine/model/error.hpp"
#include "tests/support/text.hpp"
#include "tests/support/xml_check.hpp"

namespace pitwall {
namespace {

using testing::count_occurrences;

using api::svg::Chart;
using api::svg::Panel;
using api::svg::Series;

Chart two_panels() {
  Chart c;
  c.title = "test <chart> & \"quotes\"";
  c.x_label = "s [m]";
  Series a{"v a", {0, 1, 2, 3}, {1, 4, 2, 5}, "", false, false, true, 1.3};
  Series b{"v b", {0, 1, 2, 3}, {2, NAN, 3, 1}, "", true, true, true, 1.3};
  c.panels.push_back({"v [km/h]", {a, b}, {}, {}, 120.0, {}});
  Series d{"P", {0, 3}, {-1, 1}, "#123456", false, false, true, 1.0};
  c.panels.push_back({"P [kW]", {d}, {}, {}, 80.0, {0.0}});
  c.bands = {{0.5, 1.5, {}, {}}, {2.5, 9.0, "#ffeeee", "coast"}};
  c.band_label = "braking";
  return c;
}

TEST(SvgPlot, WritesWellFormedXmlWithPanelsSeriesAndBands) {
  const std::string svg = api::svg::render_svg(two_panels());
  const std::string error = test::xml_error(svg);
  EXPECT_TRUE(error.empty()) << error;
  EXPECT_EQ(count_occurrences(svg, "<g class=\"panel\""), 2u);
  EXPECT_EQ(count_occurrences(svg, "<g class=\"series\""), 3u);
  // Two bands behind each of the two panels (the second is clipped to the x range).
  EXPECT_EQ(count_occurrences(svg, "class=\"band\""), 4u);
  // The NaN breaks the second series' line into two polylines.
  EXPECT_EQ(count_occurrences(svg, "<polyline"), 4u);
  EXPECT_EQ(count_occurrences(svg, "<circle"), 3u);  // markers only at finite points
  EXPECT_NE(svg.find(">v [km/h]</text>"), std::string::npos);
  EXPECT_NE(svg.find(">P [kW]</text>"), std::string::npos);
  EXPECT_NE(svg.find(">s [m]</text>"), std::string::npos);
  EXPECT_NE(svg.find("test &lt;chart&gt; &amp; &quot;quotes&quot;"), std::string::npos);
  EXPECT_NE(svg.find(">braking</text>"), std::string::npos);
  EXPECT_NE(svg.find(">coast</text>"), std::string::npos);
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);
  EXPECT_NE(svg.find("#123456"), std::string::npos);
}

TEST(SvgPlot, AMarkerOnTheEdgeIsDrawnWholeAboveTheFrameAndOneOutsideIsNot) {
  Chart c;
  c.x_label = "m_f [kg]";
  c.x_min = 90.0;
  c.x_max = 110.0;
  // The last point sits on the right edge (an optimum at the fuel limit); the first is outside.
  Series s{"optimum", {80.0, 100.0, 110.0}, {1.0, 2.0, 3.0}, "#000000", false, true, false, 1.0};
  c.panels.push_back({"T [s]", {s}, {}, {}, 120.0, {}});
  const std::string svg = api::svg::render_svg(c);
  EXPECT_TRUE(test::xml_error(svg).empty());
  EXPECT_EQ(count_occurrences(svg, "<circle"), 2u);
  // Drawn after the plot area's frame and out of its clip group, so the axis line does not
  // cover half of it.
  const auto frame = svg.find("fill=\"none\" stroke=\"#333\"");
  const auto marker = svg.find("<g class=\"markers\"");
  ASSERT_NE(frame, std::string::npos);
  ASSERT_NE(marker, std::string::npos);
  EXPECT_GT(marker, frame);
  EXPECT_GT(marker, svg.find("</g>", svg.find("clip-path=")));
}

TEST(SvgPlot, NiceTicksAreRoundAndInsideTheRange) {
  const auto t = api::svg::nice_ticks(0.0, 5355.4, 10);
  ASSERT_GE(t.size(), 5u);
  EXPECT_DOUBLE_EQ(t.front(), 0.0);
  EXPECT_LE(t.back(), 5355.4);
  const double step = t[1] - t[0];
  EXPECT_DOUBLE_EQ(step, 500.0);
  const auto u = api::svg::nice_ticks(-0.37, 0.81, 5);
  for (double v : u) {
    EXPECT_GE(v, -0.37 - 1e-12);
    EXPECT_LE(v, 0.81 + 1e-12);
    EXPECT_NEAR(std::round(v / 0.2) * 0.2, v, 1e-9);
  }
  EXPECT_TRUE(api::svg::nice_ticks(1.0, 1.0, 5).empty());
}

TEST(SvgPlot, BandsFromMaskAreTheRunsOfTrueSamples) {
  const std::vector<double> x{0, 5, 10, 15, 20};
  const auto b = api::svg::bands_from_mask(x, {true, false, true, true, true}, 25.0);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_DOUBLE_EQ(b[0].x0, 0.0);
  EXPECT_DOUBLE_EQ(b[0].x1, 5.0);
  EXPECT_DOUBLE_EQ(b[1].x0, 10.0);
  EXPECT_DOUBLE_EQ(b[1].x1, 25.0);
}

TEST(SvgPlot, MalformedChartsAreNamedErrors) {
  Chart empty;
  EXPECT_THROW(api::svg::render_svg(empty), engine::InputError);
  Chart bad = two_panels();
  bad.panels[1].series[0].y.push_back(3.0);
  try {
    api::svg::render_svg(bad);
    FAIL() << "no error";
  } catch (const engine::InputError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_EQ(e.problems()[0].field, "chart: panels[1].series[0] (P)");
    EXPECT_EQ(e.problems()[0].limit, "equal lengths");
  }
  EXPECT_THROW(api::svg::write_svg_file(two_panels(), "/nonexistent-dir/x.svg", "--plot"),
               engine::InputError);
}

TEST(XmlCheck, RejectsMalformedDocuments) {
  EXPECT_TRUE(test::xml_error("<a><b x=\"1\"/>t &amp; u</a>").empty());
  EXPECT_FALSE(test::xml_error("<a><b></a>").empty());
  EXPECT_FALSE(test::xml_error("<a x=1></a>").empty());
  EXPECT_FALSE(test::xml_error("<a>&bogus;</a>").empty());
  EXPECT_FALSE(test::xml_error("<a></a><b></b>").empty());
  EXPECT_FALSE(test::xml_error("<a>").empty());
}

}  // namespace
}  // namespace pitwall
