#include "api/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "engine/model/error.hpp"

namespace pitwall::api::svg {
namespace {

// Layout in px. The left margin holds the y tick labels and the rotated y label.
constexpr double kLeft = 78.0;
constexpr double kRight = 18.0;
constexpr double kTitleH = 30.0;
constexpr double kLegendH = 20.0;  // above each panel
constexpr double kGap = 8.0;       // between panels
constexpr double kBottom = 46.0;   // x tick labels and x label
constexpr double kFont = 11.0;

// Colour-blind-safe palette (Okabe-Ito), then greys.
const char* const kPalette[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00",
                                "#56B4E9", "#000000", "#F0E442", "#777777"};

std::string esc(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", x);
  return buf;
}

// Tick label: as few digits as the tick step needs.
std::string tick_text(double v, double step) {
  if (std::abs(v) < 1e-12 * std::max(1.0, step)) v = 0.0;
  int decimals = 0;
  if (step > 0.0 && step < 1.0) decimals = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  decimals = std::clamp(decimals, 0, 6);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

struct Range1 {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

// A linear map from data to px.
struct Axis {
  double d0, d1, p0, p1;
  double operator()(double v) const { return p0 + (v - d0) / (d1 - d0) * (p1 - p0); }
};

void check(const Chart& chart) {
  std::vector<engine::FieldProblem> problems;
  if (chart.panels.empty()) problems.push_back({"chart", "has no panels", ">= 1 panel"});
  for (std::size_t p = 0; p < chart.panels.size(); ++p) {
    for (std::size_t s = 0; s < chart.panels[p].series.size(); ++s) {
      const auto& ser = chart.panels[p].series[s];
      if (ser.x.size() != ser.y.size()) {
        problems.push_back({"chart: panels[" + std::to_string(p) + "].series[" + std::to_string(s) +
                                "] (" + ser.label + ")",
                            "has " + std::to_string(ser.x.size()) + " x and " +
                                std::to_string(ser.y.size()) + " y values",
                            "equal lengths"});
      }
    }
  }
  if (!problems.empty()) throw engine::InputError(std::move(problems));
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(std::isfinite(lo) && std::isfinite(hi)) || hi <= lo || target < 1) return ticks;
  // The round step (1, 2 or 5 times a power of ten) whose tick count is closest to `target`.
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  double best = std::numeric_limits<double>::infinity();
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    const double miss = std::abs((hi - lo) / (m * mag) - target);
    if (miss < best) {
      best = miss;
      step = m * mag;
    }
  }
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (double v = first; v <= hi + 1e-9 * step; v += step) ticks.push_back(v);
  return ticks;
}

std::vector<Band> bands_from_mask(const std::vector<double>& x, const std::vector<bool>& mask,
                                  double x_end) {
  std::vector<Band> out;
  const std::size_t n = std::min(x.size(), mask.size());
  for (std::size_t i = 0; i < n;) {
    if (!mask[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && mask[j]) ++j;
    out.push_back({x[i], j < n ? x[j] : x_end, {}, {}});
    i = j;
  }
  return out;
}

std::string render_svg(const Chart& chart) {
  check(chart);
  Range1 xr;
  for (const auto& p : chart.panels) {
    for (const auto& s : p.series) {
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (std::isfinite(s.y[i])) xr.add(s.x[i]);
      }
    }
  }
  double x0 = chart.x_min.value_or(xr.empty() ? 0.0 : xr.lo);
  double x1 = chart.x_max.value_or(xr.empty() ? 1.0 : xr.hi);
  if (!(x1 > x0)) x1 = x0 + 1.0;

  const double width = chart.width_px;
  double height = kTitleH + kBottom;
  for (const auto& p : chart.panels) height += kLegendH + p.height_px + kGap;
  const Axis ax{x0, x1, kLeft, width - kRight};
  const std::vector<double> xticks = nice_ticks(x0, x1, 10);
  const double xstep = xticks.size() > 1 ? xticks[1] - xticks[0] : (x1 - x0);

  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(width) << "\" height=\""
    << num(height) << "\" viewBox=\"0 0 " << num(width) << " " << num(height)
    << "\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"" << num(kFont) << "\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (!chart.title.empty()) {
    o << "<text class=\"title\" x=\"" << num(width / 2) << "\" y=\"20\" text-anchor=\"middle\" "
      << "font-size=\"14\" font-weight=\"bold\">" << esc(chart.title) << "</text>\n";
  }

  std::size_t colour = 0;
  double top = kTitleH;
  for (std::size_t pi = 0; pi < chart.panels.size(); ++pi) {
    const Panel& p = chart.panels[pi];
    const bool last = pi + 1 == chart.panels.size();
    const double plot_top = top + kLegendH;
    const double plot_bottom = plot_top + p.height_px;

    Range1 yr;
    for (const auto& s : p.series) {
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (s.x[i] >= x0 && s.x[i] <= x1) yr.add(s.y[i]);
      }
    }
    for (double h : p.h_lines) yr.add(h);
    double y0 = yr.empty() ? 0.0 : yr.lo;
    double y1 = yr.empty() ? 1.0 : yr.hi;
    const double pad = y1 > y0 ? 0.05 * (y1 - y0) : std::max(1.0, std::abs(y0) * 0.1);
    y0 = p.y_min.value_or(y0 - pad);
    y1 = p.y_max.value_or(y1 + pad);
    if (!(y1 > y0)) y1 = y0 + 1.0;
    const Axis ay{y0, y1, plot_bottom, plot_top};

    o << "<g class=\"panel\" id=\"panel-" << pi << "\">\n";
    // Clip everything drawn in data coordinates to the plot area.
    o << "<clipPath id=\"clip-" << pi << "\"><rect x=\"" << num(kLeft) << "\" y=\"" << num(plot_top)
      << "\" width=\"" << num(ax.p1 - ax.p0) << "\" height=\"" << num(p.height_px)
      << "\"/></clipPath>\n";
    o << "<g clip-path=\"url(#clip-" << pi << ")\">\n";
    for (const Band& b : chart.bands) {
      const double bx0 = ax(std::max(b.x0, x0));
      const double bx1 = ax(std::min(b.x1, x1));
      if (bx1 <= bx0) continue;
      o << "<rect class=\"band\" x=\"" << num(bx0) << "\" y=\"" << num(plot_top) << "\" width=\""
        << num(std::max(bx1 - bx0, 0.5)) << "\" height=\"" << num(p.height_px) << "\" fill=\""
        << esc(b.color.empty() ? chart.band_color : b.color) << "\"/>\n";
    }
    // Grid.
    const std::vector<double> yticks = nice_ticks(y0, y1, std::max(2, int(p.height_px / 35)));
    const double ystep = yticks.size() > 1 ? yticks[1] - yticks[0] : (y1 - y0);
    for (double t : xticks) {
      o << "<line x1=\"" << num(ax(t)) << "\" y1=\"" << num(plot_top) << "\" x2=\"" << num(ax(t))
        << "\" y2=\"" << num(plot_bottom) << "\" stroke=\"#000\" stroke-opacity=\"0.08\"/>\n";
    }
    for (double t : yticks) {
      o << "<line x1=\"" << num(ax.p0) << "\" y1=\"" << num(ay(t)) << "\" x2=\"" << num(ax.p1)
        << "\" y2=\"" << num(ay(t)) << "\" stroke=\"#000\" stroke-opacity=\"0.08\"/>\n";
    }
    for (double h : p.h_lines) {
      o << "<line x1=\"" << num(ax.p0) << "\" y1=\"" << num(ay(h)) << "\" x2=\"" << num(ax.p1)
        << "\" y2=\"" << num(ay(h)) << "\" stroke=\"#000\" stroke-opacity=\"0.5\" "
        << "stroke-width=\"0.8\"/>\n";
    }
    // Series. Markers are drawn after the frame and unclipped (those whose centre is in the plot
    // area), so that a point on the edge, e.g. an optimum at the end of a range, stays whole and
    // above the axis line.
    std::vector<std::string> colours;
    std::ostringstream markers;
    for (const Series& s : p.series) {
      const std::string c =
          s.color.empty() ? kPalette[colour++ % (sizeof kPalette / sizeof *kPalette)] : s.color;
      colours.push_back(c);
      o << "<g class=\"series\" data-label=\"" << esc(s.label) << "\">\n";
      if (s.line) {
        std::string points;
        auto flush = [&] {
          if (points.empty()) return;
          o << "<polyline fill=\"none\" stroke=\"" << esc(c) << "\" stroke-width=\""
            << num(s.width_px) << "\"" << (s.dashed ? " stroke-dasharray=\"5,3\"" : "")
            << " stroke-linejoin=\"round\" points=\"" << points << "\"/>\n";
          points.clear();
        };
        for (std::size_t i = 0; i < s.x.size(); ++i) {
          if (!(std::isfinite(s.x[i]) && std::isfinite(s.y[i]))) {
            flush();
            continue;
          }
          if (!points.empty()) points += ' ';
          points += num(ax(s.x[i])) + "," + num(ay(s.y[i]));
        }
        flush();
      }
      if (s.markers) {
        markers << "<g class=\"markers\" data-label=\"" << esc(s.label) << "\">\n";
        constexpr double kSlack = 0.01;  // px: a point on the edge is in
        for (std::size_t i = 0; i < s.x.size(); ++i) {
          if (!(std::isfinite(s.x[i]) && std::isfinite(s.y[i]))) continue;
          const double cx = ax(s.x[i]), cy = ay(s.y[i]);
          if (cx < ax.p0 - kSlack || cx > ax.p1 + kSlack || cy < plot_top - kSlack ||
              cy > plot_bottom + kSlack)
            continue;
          markers << "<circle cx=\"" << num(cx) << "\" cy=\"" << num(cy) << "\" r=\"2.6\" fill=\""
                  << esc(c) << "\"/>\n";
        }
        markers << "</g>\n";
      }
      o << "</g>\n";
    }
    o << "</g>\n";  // clip
    // Frame, ticks, labels.
    o << "<rect x=\"" << num(kLeft) << "\" y=\"" << num(plot_top) << "\" width=\""
      << num(ax.p1 - ax.p0) << "\" height=\"" << num(p.height_px)
      << "\" fill=\"none\" stroke=\"#333\" stroke-width=\"0.8\"/>\n";
    o << markers.str();
    for (double t : yticks) {
      o << "<text x=\"" << num(kLeft - 5) << "\" y=\"" << num(ay(t) + 3.5)
        << "\" text-anchor=\"end\">" << esc(tick_text(t, ystep)) << "</text>\n";
    }
    const double ymid = (plot_top + plot_bottom) / 2;
    o << "<text class=\"y-label\" x=\"14\" y=\"" << num(ymid)
      << "\" text-anchor=\"middle\" transform=\"rotate(-90 14 " << num(ymid) << ")\">"
      << esc(p.y_label) << "</text>\n";
    if (last) {
      for (double t : xticks) {
        o << "<text x=\"" << num(ax(t)) << "\" y=\"" << num(plot_bottom + 15)
          << "\" text-anchor=\"middle\">" << esc(tick_text(t, xstep)) << "</text>\n";
      }
      o << "<text class=\"x-label\" x=\"" << num((ax.p0 + ax.p1) / 2) << "\" y=\""
        << num(plot_bottom + 35) << "\" text-anchor=\"middle\">" << esc(chart.x_label)
        << "</text>\n";
    }
    // Legend, left to right above the plot area.
    double lx = kLeft + 4;
    const double ly = top + kLegendH - 6;
    auto legend_entry = [&](const std::string& label, const std::string& c, bool dashed, bool box) {
      if (box) {
        o << "<rect x=\"" << num(lx) << "\" y=\"" << num(ly - 8) << "\" width=\"18\" "
          << "height=\"10\" fill=\"" << esc(c) << "\" stroke=\"#999\" stroke-width=\"0.5\"/>\n";
      } else {
        o << "<line x1=\"" << num(lx) << "\" y1=\"" << num(ly - 3) << "\" x2=\"" << num(lx + 18)
          << "\" y2=\"" << num(ly - 3) << "\" stroke=\"" << esc(c) << "\" stroke-width=\"2\""
          << (dashed ? " stroke-dasharray=\"5,3\"" : "") << "/>\n";
      }
      o << "<text class=\"legend\" x=\"" << num(lx + 22) << "\" y=\"" << num(ly) << "\">"
        << esc(label) << "</text>\n";
      // Approximate text width: 0.55 em per character.
      lx += 22 + 0.55 * kFont * static_cast<double>(label.size()) + 16;
    };
    for (std::size_t s = 0; s < p.series.size(); ++s) {
      if (!p.series[s].label.empty())
        legend_entry(p.series[s].label, colours[s], p.series[s].dashed, false);
    }
    if (pi == 0) {
      std::vector<std::string> seen;
      for (const Band& b : chart.bands) {
        const std::string& label = b.label.empty() ? chart.band_label : b.label;
        if (label.empty() || std::find(seen.begin(), seen.end(), label) != seen.end()) continue;
        seen.push_back(label);
        legend_entry(label, b.color.empty() ? chart.band_color : b.color, false, true);
      }
    }
    o << "</g>\n";
    top = plot_bottom + kGap;
  }
  o << "</svg>\n";
  return o.str();
}

void write_svg_file(const Chart& chart, const std::filesystem::path& path,
                    const std::string& field) {
  const std::string text = render_svg(chart);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (f) f << text;
  if (!f) {
    throw engine::InputError(field, "cannot write '" + path.string() + "'", "a writable file path");
  }
}

}  // namespace pitwall::api::svg
