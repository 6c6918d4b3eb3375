#pragma once
// A small SVG line-chart writer, no dependency: stacked panels sharing one x axis, several
// series per panel, a legend per panel, axis labels with units, and shaded x-intervals drawn
// behind every panel (corners and braking zones in the paper's Figs. 5-6). Used for the lap
// plot (`pitwall lap --plot`), docs/validation.md and the paper's later figures (sweeps and
// maps are single-panel charts with markers).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace pitwall::api::svg {

struct Series {
  std::string label;         // legend text; empty: not in the legend
  std::vector<double> x, y;  // same length; a non-finite y breaks the line
  std::string color;         // CSS colour; empty: the next colour of the palette
  bool dashed = false;
  bool markers = false;  // a dot at every point (sweeps)
  bool line = true;      // false with markers: a scatter
  double width_px = 1.3;
};

// A shaded interval of x, drawn behind all panels.
struct Band {
  double x0 = 0.0;
  double x1 = 0.0;
  std::string color;       // empty: the chart's band colour
  std::string label = {};  // legend entry (first panel), once per label; empty: band_label
};

struct Panel {
  std::string y_label;  // with its unit, e.g. "v [km/h]"
  std::vector<Series> series;
  std::optional<double> y_min, y_max;  // default: the data's range, padded
  double height_px = 150.0;
  std::vector<double> h_lines;  // thin horizontal reference lines (e.g. y = 0)
};

struct Chart {
  std::string title;
  std::string x_label;  // with its unit, e.g. "s [m]"
  std::vector<Panel> panels;
  std::vector<Band> bands;
  std::string band_color = "#e4e4e4";
  std::string band_label;              // legend entry for the shading (first panel); empty: none
  std::optional<double> x_min, x_max;  // default: the data's range
  double width_px = 960.0;
};

// At most about `target` round tick values (steps of 1, 2 or 5 times a power of ten) in [lo, hi].
std::vector<double> nice_ticks(double lo, double hi, int target);

// The chart as a standalone SVG document. Throws engine::InputError (field "chart") for a chart
// without panels or with a series whose x and y lengths differ.
std::string render_svg(const Chart& chart);

// Writes render_svg(chart) to `path`; InputError naming `field` when the file cannot be written.
void write_svg_file(const Chart& chart, const std::filesystem::path& path,
                    const std::string& field);

// Helpers for callers building bands: the maximal runs of consecutive samples where `mask` is
// true, as x-intervals [x[first], x[last + 1]) (the last run ends at `x_end`).
std::vector<Band> bands_from_mask(const std::vector<double>& x, const std::vector<bool>& mask,
                                  double x_end);

}  // namespace pitwall::api::svg
