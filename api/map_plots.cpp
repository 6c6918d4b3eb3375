#include "api/map_plots.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <fmt/format.h>

#include "engine/model/error.hpp"

namespace pitwall::api {
namespace {

namespace fs = std::filesystem;
using engine::LapTimeMap;
using engine::MapPoint;

constexpr double kMj = 1e-6;
// Okabe-Ito (colour-blind safe), as svg_plot's palette; explicit so a line and its markers match.
const char* const kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                "#E69F00", "#56B4E9", "#000000"};
constexpr std::size_t kMaxLines = 5;      // lines per panel of Figs. 7 and 9
constexpr std::size_t kMaxSlices = 7;     // ΔE_b slices per panel of Fig. 10
constexpr double kMatchTolerance = 1e-6;  // of a range's width: "lies on the cross-section"

const char* colour(std::size_t i) {
  return kColours[i % (sizeof kColours / sizeof *kColours)];
}

double tolerance(const engine::InputRange& r) {
  return kMatchTolerance * std::max(1.0, r.max - r.min);
}

bool near(double a, double b, double tol) {
  return std::abs(a - b) <= tol;
}

// The distinct values of a field over `points`, ascending (values within `tol` are one).
template <class F>
std::vector<double> distinct(const std::vector<const MapPoint*>& points, F field, double tol) {
  std::vector<double> v;
  for (const auto* p : points) v.push_back(field(*p));
  std::sort(v.begin(), v.end());
  std::vector<double> out;
  for (double x : v) {
    if (out.empty() || x - out.back() > tol) out.push_back(x);
  }
  return out;
}

// At most `n` of `values`, spread evenly over them (first and last included), plus `keep` if
// it is one of them.
std::vector<double> spread(const std::vector<double>& values, std::size_t n,
                           std::optional<double> keep, double tol) {
  if (values.size() <= n) return values;
  std::vector<double> out;
  for (std::size_t k = 0; k < n; ++k) {
    out.push_back(values[(k * (values.size() - 1) + (n - 1) / 2) / (n - 1)]);
  }
  if (keep) {
    const bool present =
        std::any_of(out.begin(), out.end(), [&](double v) { return near(v, *keep, tol); });
    const bool in_values =
        std::any_of(values.begin(), values.end(), [&](double v) { return near(v, *keep, tol); });
    if (!present && in_values) {
      // Replace the nearest interior value, so the ends stay.
      std::size_t best = 1;
      for (std::size_t k = 1; k + 1 < out.size(); ++k) {
        if (std::abs(out[k] - *keep) < std::abs(out[best] - *keep)) best = k;
      }
      out[best] = *keep;
      std::sort(out.begin(), out.end());
    }
  }
  return out;
}

// n values evenly over [lo, hi].
std::vector<double> linspace(double lo, double hi, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(lo + (hi - lo) * i / (n - 1));
  return v;
}

std::vector<const MapPoint*> ok_points(const std::vector<MapPoint>& points, bool nominal) {
  std::vector<const MapPoint*> out;
  for (const auto& p : points) {
    if (p.is_lap() && p.nominal == nominal) out.push_back(&p);
  }
  return out;
}

svg::Series line(const std::string& label, std::vector<double> x, std::vector<double> y,
                 const std::string& c, bool dashed = false) {
  svg::Series s;
  s.label = label;
  s.x = std::move(x);
  s.y = std::move(y);
  s.color = c;
  s.dashed = dashed;
  s.width_px = 1.6;
  return s;
}

svg::Series scatter(const std::string& label, std::vector<double> x, std::vector<double> y,
                    const std::string& c) {
  svg::Series s = line(label, std::move(x), std::move(y), c);
  s.markers = true;
  s.line = false;
  return s;
}

double nominal_at(const LapTimeMap& map, double fuel_j, double battery_delta_j, double mass_kg) {
  return engine::nominal_lap_time_s(map, fuel_j, battery_delta_j, mass_kg);
}

double piece_value(const engine::MapEval& e, MapPiece piece) {
  switch (piece) {
    case MapPiece::kN1:
      return e.n1.value;
    case MapPiece::kN2:
      return e.n2.value;
    case MapPiece::kBatteryCorrection:
      return e.battery_correction_s;
    case MapPiece::kNominal:
      break;
  }
  return e.nominal.value;
}

// A fitted line: `piece` of the map at `inputs`, plotted against x (in display units), appended
// to panel `p` (which becomes the figure's next panel) and recorded in fig.lines.
void add_line(MapFigure& fig, svg::Panel& p, const LapTimeMap& map, MapPiece piece,
              std::vector<engine::MapInput> inputs, std::vector<double> x, const std::string& label,
              const std::string& c, bool dashed = false) {
  std::vector<double> y;
  for (const auto& in : inputs) y.push_back(piece_value(engine::evaluate_map(map, in), piece));
  fig.lines.push_back({fig.chart.panels.size(), p.series.size(), piece, std::move(inputs)});
  p.series.push_back(line(label, std::move(x), std::move(y), c, dashed));
}

std::string mj_label(const char* name, double j) {
  return std::string(name) + " = " + fmt::format("{:.3g}", j * kMj) + " MJ";
}

// Fig. 7: T_nom vs ΔE_f for several ΔE_b at the chosen mass.
MapFigure fuel_figure(const LapTimeMap& map, const std::vector<const MapPoint*>& nominal,
                      const MapPlotInputs& in, const std::string& title, int samples) {
  const auto& r = map.ranges;
  const double tol_b = tolerance(r.battery_delta_j), tol_m = tolerance(r.mass_kg);
  auto batteries = distinct(
      nominal, [](const MapPoint& p) { return p.battery_delta_j; }, tol_b);
  if (batteries.empty()) batteries = linspace(r.battery_delta_j.min, r.battery_delta_j.max, 5);
  batteries = spread(batteries, kMaxLines, in.battery_delta_j, tol_b);
  const auto fuel = linspace(r.fuel_j.min, r.fuel_j.max, samples);
  std::vector<double> fuel_mj;
  for (double f : fuel) fuel_mj.push_back(f * kMj);

  MapFigure fig{"fig7-fuel", "7", {}, {}};
  fig.chart.title =
      title + ": T_nom vs ΔE_f at m = " + fmt::format("{:.1f}", in.mass_kg) + " kg (Fig. 7)";
  fig.chart.x_label = "ΔE_f [MJ]";
  svg::Panel p;
  p.y_label = "T_nom [s]";
  p.height_px = 360.0;
  for (std::size_t k = 0; k < batteries.size(); ++k) {
    std::vector<engine::MapInput> at;
    for (double f : fuel) at.push_back({f, batteries[k], in.mass_kg, r.battery_init_j.min});
    add_line(fig, p, map, MapPiece::kNominal, at, fuel_mj, mj_label("ΔE_b", batteries[k]),
             colour(k));
    std::vector<double> px, py;
    for (const auto* q : nominal) {
      if (near(q->battery_delta_j, batteries[k], tol_b) && near(q->mass_kg, in.mass_kg, tol_m)) {
        px.push_back(q->fuel_j * kMj);
        py.push_back(q->lap_time_s);
      }
    }
    if (!px.empty()) p.series.push_back(scatter("", px, py, colour(k)));
  }
  fig.chart.panels.push_back(std::move(p));
  return fig;
}

// Fig. 8: N1, N2 and max{N1, N2} at (ΔE_b, m), the rising branch shaded.
MapFigure branch_figure(const LapTimeMap& map, const std::vector<const MapPoint*>& nominal,
                        const MapPlotInputs& in, const std::string& title, int samples) {
  const auto& r = map.ranges;
  const double tol_b = tolerance(r.battery_delta_j), tol_m = tolerance(r.mass_kg);
  const auto fuel = linspace(r.fuel_j.min, r.fuel_j.max, samples);
  std::vector<double> x, tmax;
  std::vector<engine::MapInput> inputs;
  std::vector<bool> rising;
  for (double f : fuel) {
    inputs.push_back({f, in.battery_delta_j, in.mass_kg, r.battery_init_j.min});
    const auto e = engine::evaluate_map(map, inputs.back());
    x.push_back(f * kMj);
    tmax.push_back(e.nominal.value);
    rising.push_back(e.n2.value > e.n1.value);
  }
  std::vector<double> px, py;
  for (const auto* q : nominal) {
    if (near(q->battery_delta_j, in.battery_delta_j, tol_b) &&
        near(q->mass_kg, in.mass_kg, tol_m)) {
      px.push_back(q->fuel_j * kMj);
      py.push_back(q->lap_time_s);
    }
  }
  MapFigure fig{"fig8-branches", "8", {}, {}};
  fig.chart.title = title + ": N1, N2 and max{N1, N2} at " + mj_label("ΔE_b", in.battery_delta_j) +
                    ", m = " + fmt::format("{:.1f}", in.mass_kg) + " kg (Fig. 8)";
  fig.chart.x_label = "ΔE_f [MJ]";
  svg::Panel p;
  p.y_label = "T_nom [s]";
  p.height_px = 360.0;
  add_line(fig, p, map, MapPiece::kN1, inputs, x, "N1 (falling branch)", colour(0), true);
  add_line(fig, p, map, MapPiece::kN2, inputs, x, "N2 (rising branch)", colour(1), true);
  add_line(fig, p, map, MapPiece::kNominal, inputs, x, "T_nom = max{N1, N2} (58)", "#000000");
  if (!px.empty()) p.series.push_back(scatter("solved laps", px, py, colour(2)));
  // Each network extrapolated past its branch runs off the scale: frame the max and the data.
  double lo = *std::min_element(tmax.begin(), tmax.end());
  double hi = *std::max_element(tmax.begin(), tmax.end());
  for (double t : py) {
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  const double pad = 0.08 * std::max(hi - lo, 1e-3);
  p.y_min = lo - pad;
  p.y_max = hi + pad;
  fig.chart.panels.push_back(std::move(p));
  fig.chart.bands = svg::bands_from_mask(x, rising, x.back());
  fig.chart.band_color = "#f3e3b0";
  fig.chart.band_label = "N2 > N1 (past the kink)";
  return fig;
}

// Fig. 9: T_nom vs m for a few ΔE_f at the chosen ΔE_b.
MapFigure mass_figure(const LapTimeMap& map, const std::vector<const MapPoint*>& nominal,
                      const MapPlotInputs& in, const std::string& title, int samples) {
  const auto& r = map.ranges;
  const double tol_b = tolerance(r.battery_delta_j), tol_f = tolerance(r.fuel_j);
  auto fuels = distinct(
      nominal, [](const MapPoint& p) { return p.fuel_j; }, tol_f);
  if (fuels.empty()) fuels = linspace(r.fuel_j.min, r.fuel_j.max, 5);
  fuels = spread(fuels, kMaxLines, std::nullopt, tol_f);
  const auto mass = linspace(r.mass_kg.min, r.mass_kg.max, std::max(20, samples / 4));
  MapFigure fig{"fig9-mass", "9", {}, {}};
  fig.chart.title = title + ": T_nom vs m at " + mj_label("ΔE_b", in.battery_delta_j) + " (Fig. 9)";
  fig.chart.x_label = "m [kg]";
  svg::Panel p;
  p.y_label = "T_nom [s]";
  p.height_px = 360.0;
  for (std::size_t k = 0; k < fuels.size(); ++k) {
    std::vector<engine::MapInput> at;
    for (double m : mass) at.push_back({fuels[k], in.battery_delta_j, m, r.battery_init_j.min});
    add_line(fig, p, map, MapPiece::kNominal, at, mass, mj_label("ΔE_f", fuels[k]), colour(k));
    std::vector<double> px, py;
    for (const auto* q : nominal) {
      if (near(q->fuel_j, fuels[k], tol_f) && near(q->battery_delta_j, in.battery_delta_j, tol_b)) {
        px.push_back(q->mass_kg);
        py.push_back(q->lap_time_s);
      }
    }
    if (!px.empty()) p.series.push_back(scatter("", px, py, colour(k)));
  }
  fig.chart.panels.push_back(std::move(p));
  return fig;
}

// Fig. 10: ΔT_b vs E_b,init for every ΔE_b of the battery-limit data; the markers are the
// residuals T - T_nom the correction was fitted to (battery_fit.hpp).
MapFigure battery_figure(const LapTimeMap& map, const std::vector<const MapPoint*>& battery,
                         const std::string& title, int samples) {
  const auto& r = map.ranges;
  const double tol_b = tolerance(r.battery_delta_j);
  auto slices = distinct(
      battery, [](const MapPoint& p) { return p.battery_delta_j; }, tol_b);
  if (slices.empty()) slices = linspace(r.battery_delta_j.min, r.battery_delta_j.max, 5);
  MapFigure fig{"fig10-battery", "10", {}, {}};
  fig.chart.title = title + ": battery correction ΔT_b vs E_b,init (Fig. 10)";
  fig.chart.x_label = "E_b,init [MJ]";
  // More slices than a legend holds: several panels sharing the E_b,init axis.
  const std::size_t panels = (slices.size() + kMaxSlices - 1) / kMaxSlices;
  for (std::size_t pi = 0; pi < panels; ++pi) {
    svg::Panel p;
    p.y_label = "ΔT_b [s]";
    p.height_px = panels == 1 ? 320.0 : 220.0;
    p.h_lines.push_back(0.0);
    std::size_t line_no = 0;
    for (std::size_t k = pi; k < slices.size(); k += panels) {
      const double b = slices[k];
      std::vector<double> px, py;
      double lo = r.battery_init_j.min, hi = r.battery_init_j.max;
      std::vector<double> inits;
      for (const auto* q : battery) {
        if (!near(q->battery_delta_j, b, tol_b)) continue;
        px.push_back(q->battery_init_j * kMj);
        py.push_back(q->lap_time_s - nominal_at(map, q->fuel_j, q->battery_delta_j, q->mass_kg));
        inits.push_back(q->battery_init_j);
      }
      if (!inits.empty()) {
        // The slice's admissible E_b,init (E_b,init + ΔE_b inside the window) is its data's.
        lo = *std::min_element(inits.begin(), inits.end());
        hi = *std::max_element(inits.begin(), inits.end());
      }
      std::vector<double> x;
      std::vector<engine::MapInput> q;
      for (double e : linspace(lo, hi, samples)) {
        // ΔT_b does not depend on ΔE_f or m (59)-(62).
        q.push_back({r.fuel_j.min, b, r.mass_kg.min, e});
        x.push_back(e * kMj);
      }
      const auto c = colour(line_no++);
      add_line(fig, p, map, MapPiece::kBatteryCorrection, q, x, mj_label("ΔE_b", b), c);
      if (!px.empty()) p.series.push_back(scatter("", px, py, c));
    }
    fig.chart.panels.push_back(std::move(p));
  }
  return fig;
}

}  // namespace

MapPlotInputs resolve_plot_inputs(const LapTimeMap& map, const std::vector<MapPoint>& points,
                                  const MapPlotOptions& options) {
  const auto& r = map.ranges;
  std::vector<engine::FieldProblem> problems;
  MapPlotInputs in;
  const auto nominal = ok_points(points, true);
  const double tol_m = tolerance(r.mass_kg), tol_b = tolerance(r.battery_delta_j);
  const auto masses = distinct(
      nominal, [](const MapPoint& p) { return p.mass_kg; }, tol_m);
  if (options.mass_kg) {
    in.mass_kg = *options.mass_kg;
    if (!r.mass_kg.contains(in.mass_kg)) {
      problems.push_back({"mass_kg", "is outside the map's data range (it does not extrapolate)",
                          fmt::format("{:.1f}", r.mass_kg.min) +
                              " <= mass_kg <= " + fmt::format("{:.1f}", r.mass_kg.max)});
    }
  } else {
    // The data's mass nearest the middle, so that Figs. 7-8 show solved laps.
    const double mid = 0.5 * (r.mass_kg.min + r.mass_kg.max);
    in.mass_kg = mid;
    double best = std::numeric_limits<double>::infinity();
    for (double m : masses) {
      if (std::abs(m - mid) < best) {
        best = std::abs(m - mid);
        in.mass_kg = m;
      }
    }
  }
  in.battery_delta_j = options.battery_delta_j.value_or(0.0);
  if (!r.battery_delta_j.contains(in.battery_delta_j)) {
    problems.push_back(
        {"battery_delta_mj", "is outside the map's data range (it does not extrapolate)",
         fmt::format("{:.3g}", r.battery_delta_j.min * kMj) +
             " <= battery_delta_mj <= " + fmt::format("{:.3g}", r.battery_delta_j.max * kMj)});
  }
  if (auto p = engine::limit_problem(kMapPlotSamplesLimit, options.samples, {}, "samples"))
    problems.push_back(std::move(*p));
  if (!problems.empty()) throw engine::InputError(std::move(problems));
  if (!points.empty()) {
    const bool on_line = std::any_of(nominal.begin(), nominal.end(), [&](const MapPoint* p) {
      return near(p->mass_kg, in.mass_kg, tol_m) &&
             near(p->battery_delta_j, in.battery_delta_j, tol_b);
    });
    if (!on_line) {
      std::string list;
      for (double m : masses) list += (list.empty() ? "" : ", ") + fmt::format("{:.1f}", m);
      in.notes.push_back("no solved lap lies on m = " + fmt::format("{:.1f}", in.mass_kg) +
                         " kg, " + mj_label("ΔE_b", in.battery_delta_j) +
                         ": Figs. 7-8 show the fit only there (data masses: " + list + " kg)");
    }
  }
  return in;
}

std::vector<MapFigure> map_figures(const LapTimeMap& map, const std::vector<MapPoint>& points,
                                   const MapPlotInputs& inputs, const std::string& title,
                                   int samples) {
  const auto nominal = ok_points(points, true);
  const auto battery = ok_points(points, false);
  return {fuel_figure(map, nominal, inputs, title, samples),
          branch_figure(map, nominal, inputs, title, samples),
          mass_figure(map, nominal, inputs, title, samples),
          battery_figure(map, battery, title, samples)};
}

Report plot_map(const StoredMap& map, const MapPlotRequest& request) {
  auto csv = map.path;
  csv.replace_extension(".points.csv");
  std::vector<MapPoint> points;
  Report report;
  if (fs::exists(csv)) {
    points = read_map_points(map);
  } else {
    report.notes.push_back("no points file " + csv.string() +
                           " beside the map: the figures show the fitted map only");
  }
  const auto inputs = resolve_plot_inputs(map.document.map, points, request.options);
  const auto& prov = map.document.provenance;
  std::string title = "map " + map.id.substr(0, 12);
  if (prov.contains("track") && prov["track"].is_object()) {
    title = prov["track"].value("name", "") + " " + title;
  }
  const fs::path dir = request.out_dir.empty() ? fs::path(".") : fs::path(request.out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw engine::InputError("out_dir", "cannot create '" + dir.string() + "': " + ec.message());
  const std::string stem = map.path.stem().string();
  nlohmann::json files = nlohmann::json::array();
  Table t{"map plots", {"figure", "file", "series"}, {}};
  for (const auto& fig :
       map_figures(map.document.map, points, inputs, title, request.options.samples)) {
    const auto path = dir / (stem + "-" + fig.name + ".svg");
    svg::write_svg_file(fig.chart, path, "out_dir");
    std::size_t series = 0;
    for (const auto& p : fig.chart.panels) series += p.series.size();
    files.push_back({{"figure", fig.figure}, {"file", path.string()}, {"series", series}});
    t.rows.push_back({"Fig. " + fig.figure, path.string(), series});
    report.notes.push_back("wrote " + path.string());
  }
  report.document = {{"map_id", map.id},
                     {"mass_kg", inputs.mass_kg},
                     {"battery_delta_mj", inputs.battery_delta_j * kMj},
                     {"points", points.size()},
                     {"files", files}};
  t.name = "plots";
  report.tables.push_back(std::move(t));
  report.notes.insert(report.notes.end(), inputs.notes.begin(), inputs.notes.end());
  return report;
}

}  // namespace pitwall::api
