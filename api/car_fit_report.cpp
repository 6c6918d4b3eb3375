#include "api/car_fit_report.hpp"

#include <coin/IpoptConfig.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include <fmt/format.h>

#include "api/car_io.hpp"
#include "api/race_report.hpp"
#include "api/version.hpp"
#include "engine/model/physics.hpp"

namespace pitwall::api {
namespace {

using nlohmann::json;
namespace ident = engine::ident;

constexpr double kKphPerMps = 3.6;
constexpr double kMjPerJ = 1e-6;

json kph(const std::vector<double>& v_mps) {
  json out = json::array();
  for (double v : v_mps) out.push_back(finite_or_null(v * kKphPerMps));
  return out;
}

json conditions_json(const CarFitInputs& in) {
  json out = json::array();
  for (std::size_t i = 0; i < in.problem.laps.size(); ++i) {
    const auto& c = in.problem.laps[i].conditions;
    out.push_back({{"lap", i + 1},
                   {"name", in.telemetry[i].lap.name},
                   {"mass_kg", c.mass_kg},
                   {"battery_mj", c.battery_delta_j * kMjPerJ},
                   {"battery_init_mj", c.battery_init_j * kMjPerJ}});
    if (c.overtake) out.back()["overtake"] = true;  // absent: a lap without Overtake
  }
  return out;
}

json telemetry_json(const CarFitInputs& in) {
  json out = json::array();
  for (const auto& t : in.telemetry) {
    out.push_back({{"file", t.lap.name},
                   {"sha256", t.sha256},
                   {"flavour", t.flavour},
                   {"rows", t.rows},
                   {"samples", t.lap.time_s.size()},
                   {"measured_length_m", t.lap.measured_length_m},
                   {"lap_time_s", t.lap.lap_time_s}});
  }
  return out;
}

json alignment_json(const std::vector<ident::AlignmentResult>& alignment) {
  json out = json::array();
  for (std::size_t i = 0; i < alignment.size(); ++i) {
    const auto& a = alignment[i];
    out.push_back({{"lap", i + 1},
                   {"distance_scale", a.distance_scale},
                   {"shift_m", a.shift_m},
                   {"correlation", a.correlation}});
  }
  return out;
}

json parameters_json(const std::vector<ident::FittedParameter>& parameters) {
  json out = json::array();
  for (const auto& p : parameters) {
    out.push_back({{"name", ident::to_string(p.parameter)},
                   {"start", p.start_value},
                   {"step1", p.step1_value},
                   {"fitted", p.value},
                   {"std_error", finite_or_null(p.std_error)}});
  }
  return out;
}

json stages_json(const std::vector<ident::CarFitStage>& stages) {
  json out = json::array();
  for (const auto& s : stages) {
    out.push_back({{"name", s.name},
                   {"iterations", s.iterations},
                   {"lap_solves", s.lap_solves},
                   {"cost_start", finite_or_null(s.cost_start)},
                   {"cost_end", finite_or_null(s.cost_end)},
                   {"wall_time_s", s.wall_time_s},
                   {"converged", s.converged},
                   {"message", s.message}});
  }
  return out;
}

// Means over the laps, so that one number says how well a car drives the measured laps.
json metrics_json(const std::vector<ident::LapComparison>& comparisons) {
  if (comparisons.empty()) return nullptr;
  double rms = 0.0, bias = 0.0, lap_time = 0.0, corner = 0.0;
  std::size_t corners = 0;
  for (const auto& c : comparisons) {
    rms += c.speed_rms_mps * c.speed_rms_mps;
    bias += c.speed_bias_mps;
    lap_time += std::abs(c.lap_time_model_s - c.lap_time_measured_s);
    for (const auto& k : c.corners) {
      corner += std::abs(k.model_mps - k.measured_mps);
      ++corners;
    }
  }
  const double n = static_cast<double>(comparisons.size());
  return {{"speed_rms_kph", std::sqrt(rms / n) * kKphPerMps},
          {"speed_bias_kph", bias / n * kKphPerMps},
          {"lap_time_abs_error_s", lap_time / n},
          {"corner_minimum_abs_error_kph",
           corners > 0 ? json(corner / static_cast<double>(corners) * kKphPerMps) : json()}};
}

json solver_json(const CarFitInputs& in) {
  return {{"lap_nlp", std::string("Ipopt ") + IPOPT_VERSION},
          {"refinement", "Levenberg-Marquardt (Ceres)"},
          {"lap_time_limit_s", in.options.lap_options.max_cpu_time_s}};
}

json options_json(const ident::CarFitOptions& o) {
  return {{"refine", o.refine},
          {"refine_nlp", o.refine_nlp},
          {"max_iterations", o.max_iterations},
          {"smoothing_half_window_s", o.smoothing_half_window_s},
          {"speed_band_mps", o.speed_band_mps},
          {"envelope_rank", o.envelope_rank},
          {"max_shift_m", o.max_shift_m},
          {"corner_weight", o.corner_weight},
          {"top_speed_weight", o.top_speed_weight},
          {"corner_prominence_mps", o.corner_prominence_mps}};
}

// The model's value at a corner of another comparison of the same lap (same measured minima;
// matched by position in case a model lap finds one fewer).
std::optional<double> model_at(const ident::LapComparison& c, double s_m) {
  std::optional<double> best;
  double distance = 100.0;  // m: farther than this is another corner
  for (const auto& k : c.corners) {
    if (std::abs(k.s_m - s_m) <= distance) {
      distance = std::abs(k.s_m - s_m);
      best = k.model_mps;
    }
  }
  return best;
}

json value_or_null(const std::optional<double>& v, double scale) {
  return v ? finite_or_null(*v * scale) : json();
}

// One lap's tables: the comparison (one column per car) and its corners.
void add_lap_tables(Report& report, std::size_t lap, const std::string& name,
                    const std::vector<std::pair<std::string, const ident::LapComparison*>>& cars) {
  if (cars.empty()) return;
  const ident::LapComparison& first = *cars.front().second;
  Table t{"lap " + std::to_string(lap) + " (" + name + "): measured vs model", {"quantity"}, {}};
  t.columns.push_back("measured");
  for (const auto& [label, c] : cars) t.columns.push_back(label);
  auto row = [&](const std::string& quantity, json measured, auto value) {
    std::vector<json> r{quantity, std::move(measured)};
    for (const auto& car : cars) r.push_back(value(*car.second));
    t.rows.push_back(std::move(r));
  };
  row("lap_time_s", finite_or_null(first.lap_time_measured_s),
      [](const ident::LapComparison& c) { return finite_or_null(c.lap_time_model_s); });
  row("lap_time_delta_s", nullptr, [](const ident::LapComparison& c) {
    return finite_or_null(c.lap_time_model_s - c.lap_time_measured_s);
  });
  row("top_speed_kph", finite_or_null(first.top_speed_measured_mps * kKphPerMps),
      [](const ident::LapComparison& c) { return finite_or_null(c.top_speed_model_mps * 3.6); });
  row("speed_rms_kph", nullptr,
      [](const ident::LapComparison& c) { return finite_or_null(c.speed_rms_mps * 3.6); });
  row("speed_bias_kph", nullptr,
      [](const ident::LapComparison& c) { return finite_or_null(c.speed_bias_mps * 3.6); });
  t.name = "lap-" + std::to_string(lap);
  report.tables.push_back(std::move(t));

  Table corners{
      "lap " + std::to_string(lap) + " (" + name + "): corner minima", {"corner", "s_m"}, {}};
  corners.columns.push_back("measured_kph");
  for (const auto& [label, c] : cars) corners.columns.push_back(label + "_kph");
  for (std::size_t k = 0; k < first.corners.size(); ++k) {
    const auto& corner = first.corners[k];
    std::vector<json> r{json(k + 1), corner.s_m, corner.measured_mps * kKphPerMps};
    for (const auto& car : cars) r.push_back(value_or_null(model_at(*car.second, corner.s_m), 3.6));
    corners.rows.push_back(std::move(r));
  }
  corners.name = "lap-" + std::to_string(lap) + "-corners";
  report.tables.push_back(std::move(corners));
}

}  // namespace

json lap_comparison_json(const ident::LapComparison& c) {
  json corners = json::array();
  for (std::size_t k = 0; k < c.corners.size(); ++k) {
    const auto& x = c.corners[k];
    corners.push_back({{"number", k + 1},
                       {"s_m", x.s_m},
                       {"measured_kph", x.measured_mps * kKphPerMps},
                       {"model_kph", finite_or_null(x.model_mps * kKphPerMps)},
                       {"delta_kph", finite_or_null((x.model_mps - x.measured_mps) * kKphPerMps)}});
  }
  return {
      {"speed_rms_kph", finite_or_null(c.speed_rms_mps * kKphPerMps)},
      {"speed_bias_kph", finite_or_null(c.speed_bias_mps * kKphPerMps)},
      {"top_speed_measured_kph", finite_or_null(c.top_speed_measured_mps * kKphPerMps)},
      {"top_speed_model_kph", finite_or_null(c.top_speed_model_mps * kKphPerMps)},
      {"lap_time_measured_s", finite_or_null(c.lap_time_measured_s)},
      {"lap_time_model_s", finite_or_null(c.lap_time_model_s)},
      {"lap_time_delta_s", finite_or_null(c.lap_time_model_s - c.lap_time_measured_s)},
      {"corners", corners},
      {"trace",
       {{"s_m", c.s_m}, {"measured_kph", kph(c.measured_mps)}, {"model_kph", kph(c.model_mps)}}}};
}

json car_fit_provenance(const CarFitInputs& in, const ident::CarFitResult& r) {
  return {{"format", "pitwall-car-fit/1"},
          {"telemetry", telemetry_json(in)},
          {"line", in.line},
          {"conditions", conditions_json(in)},
          {"start_car", in.start_car},
          {"regulations", in.regulations},
          {"parameters", parameters_json(r.parameters)},
          {"alignment", alignment_json(r.alignment)},
          {"metrics",
           {{"start", metrics_json(r.start_comparison)},
            {"fitted", metrics_json(r.comparison)},
            {"wall_time_s", r.wall_time_s}}},
          {"stages", stages_json(r.stages)},
          {"options", options_json(in.options)},
          {"software", "pitwall " + std::string(kVersion)},
          {"solver", solver_json(in)}};
}

Report car_fit_report(const CarFitInputs& in, const ident::CarFitResult& r) {
  Report report;
  auto& d = report.document;
  const bool ok = r.converged();
  const json provenance = car_fit_provenance(in, r);
  d["kind"] = "car_fit";
  d["converged"] = ok;
  d["status"] = ident::to_string(r.status);
  d["reason"] = r.reason;
  d["warnings"] = r.warnings;
  if (ok) {
    engine::Car car = r.car;
    car.name = in.fitted_name;
    d["car"] = to_json(car, provenance);
    // What the car is, in its own file: the start car, what was fitted and from what.
    std::string fitted, files;
    for (const auto& p : r.parameters)
      fitted += (fitted.empty() ? "" : ", ") + std::string(ident::to_string(p.parameter));
    for (const auto& t : in.telemetry) files += (files.empty() ? "" : ", ") + t.lap.name;
    d["car"]["description"] = in.problem.start_car.name + " with " + fitted +
                              " identified by `pitwall car fit` from " + files + " on the line '" +
                              in.problem.track.name +
                              "' (docs/car-fit.md); the inputs, conditions and metrics of the fit "
                              "are in provenance.";
  } else {
    d["car"] = nullptr;
  }
  d["car_file"] = nullptr;
  d["provenance"] = provenance;
  d["parameters"] = provenance["parameters"];
  d["alignment"] = provenance["alignment"];
  d["stages"] = provenance["stages"];
  d["metrics"] = provenance["metrics"];
  json laps = json::array();
  for (std::size_t i = 0; i < in.problem.laps.size(); ++i) {
    json lap{{"lap", i + 1},
             {"name", in.telemetry[i].lap.name},
             {"conditions", provenance["conditions"][i]}};
    lap["start"] =
        i < r.start_comparison.size() ? lap_comparison_json(r.start_comparison[i]) : json();
    lap["fitted"] = i < r.comparison.size() ? lap_comparison_json(r.comparison[i]) : json();
    laps.push_back(std::move(lap));
  }
  d["laps"] = laps;

  Table summary{"car fit: " + in.problem.track.name + ", start car " + in.problem.start_car.name,
                {"quantity", "value"},
                {}};
  summary.rows.push_back({"status", d["status"]});
  if (!r.reason.empty()) summary.rows.push_back({"reason", r.reason});
  summary.rows.push_back({"fitted_car", ok ? json(in.fitted_name) : json()});
  summary.rows.push_back({"laps", in.problem.laps.size()});
  summary.rows.push_back({"wall_time_s", r.wall_time_s});
  for (const auto& [key, value] : provenance["metrics"]["start"].items())
    summary.rows.push_back({"start_" + key, value});
  for (const auto& [key, value] : provenance["metrics"]["fitted"].items())
    summary.rows.push_back({"fitted_" + key, value});
  summary.name = "summary";
  report.tables.push_back(std::move(summary));

  Table parameters{"fitted parameters",
                   {"parameter", "start", "step1", "fitted", "std_error", "change_pct"},
                   {}};
  for (const auto& p : r.parameters) {
    parameters.rows.push_back(
        {ident::to_string(p.parameter), p.start_value, p.step1_value, p.value,
         finite_or_null(p.std_error),
         p.start_value != 0.0 ? finite_or_null(100.0 * (p.value / p.start_value - 1.0)) : json()});
  }
  parameters.name = "parameters";
  report.tables.push_back(std::move(parameters));

  for (std::size_t i = 0; i < in.problem.laps.size(); ++i) {
    std::vector<std::pair<std::string, const ident::LapComparison*>> cars;
    if (i < r.start_comparison.size()) cars.push_back({"start", &r.start_comparison[i]});
    if (i < r.comparison.size()) cars.push_back({ok ? "fitted" : "fit", &r.comparison[i]});
    add_lap_tables(report, i + 1, in.telemetry[i].lap.name, cars);
  }

  Table alignment{"alignment", {"lap", "distance_scale", "shift_m", "correlation"}, {}};
  for (std::size_t i = 0; i < r.alignment.size(); ++i) {
    const auto& a = r.alignment[i];
    alignment.rows.push_back({json(i + 1), a.distance_scale, a.shift_m, a.correlation});
  }
  alignment.name = "alignment";
  report.tables.push_back(std::move(alignment));

  Table stages{"stages",
               {"stage", "iterations", "lap_solves", "cost_start", "cost_end", "wall_time_s",
                "converged", "message"},
               {}};
  for (const auto& s : r.stages) {
    stages.rows.push_back({s.name, s.iterations, s.lap_solves, finite_or_null(s.cost_start),
                           finite_or_null(s.cost_end), s.wall_time_s, s.converged, s.message});
  }
  stages.name = "stages";
  report.tables.push_back(std::move(stages));

  for (const auto& w : r.warnings) report.notes.push_back("warning: " + w);
  if (!ok)
    report.notes.push_back("the fit did not converge (" + d["status"].get<std::string>() +
                           "): " + r.reason);
  return report;
}

Report car_check_report(const CarFitInputs& in, const ident::CarCheckResult& r) {
  Report report;
  auto& d = report.document;
  const bool ok = r.status == ident::CarFitStatus::kConverged;
  d["kind"] = "car_check";
  d["converged"] = ok;
  d["status"] = ident::to_string(r.status);
  d["reason"] = r.reason;
  d["warnings"] = json::array();
  d["car"] = to_json(in.problem.start_car);
  d["car_source"] = in.start_car;
  d["line"] = in.line;
  d["regulations"] = in.regulations;
  d["telemetry"] = telemetry_json(in);
  d["conditions"] = conditions_json(in);
  d["alignment"] = alignment_json(r.alignment);
  d["metrics"] = metrics_json(r.comparison);
  d["software"] = "pitwall " + std::string(kVersion);
  d["solver"] = solver_json(in);
  json laps = json::array();
  for (std::size_t i = 0; i < in.problem.laps.size(); ++i) {
    laps.push_back(
        {{"lap", i + 1},
         {"name", in.telemetry[i].lap.name},
         {"conditions", d["conditions"][i]},
         {"car", i < r.comparison.size() ? lap_comparison_json(r.comparison[i]) : json()}});
  }
  d["laps"] = laps;

  Table summary{"car check: " + in.problem.start_car.name + " on " + in.problem.track.name,
                {"quantity", "value"},
                {}};
  summary.rows.push_back({"status", d["status"]});
  if (!r.reason.empty()) summary.rows.push_back({"reason", r.reason});
  summary.rows.push_back({"laps", in.problem.laps.size()});
  if (d["metrics"].is_object()) {
    for (const auto& [key, value] : d["metrics"].items()) summary.rows.push_back({key, value});
  }
  summary.name = "summary";
  report.tables.push_back(std::move(summary));
  for (std::size_t i = 0; i < in.problem.laps.size() && i < r.comparison.size(); ++i) {
    add_lap_tables(report, i + 1, in.telemetry[i].lap.name,
                   {{in.problem.start_car.name, &r.comparison[i]}});
  }
  Table alignment{"alignment", {"lap", "distance_scale", "shift_m", "correlation"}, {}};
  for (std::size_t i = 0; i < r.alignment.size(); ++i) {
    const auto& a = r.alignment[i];
    alignment.rows.push_back({json(i + 1), a.distance_scale, a.shift_m, a.correlation});
  }
  alignment.name = "alignment";
  report.tables.push_back(std::move(alignment));
  if (!ok)
    report.notes.push_back("a lap solve failed (" + d["status"].get<std::string>() +
                           "): " + r.reason);
  return report;
}

// ---- Plots.

svg::Chart car_fit_speed_chart(const std::string& title, double length_m,
                               const std::vector<SpeedPlotLap>& laps) {
  svg::Chart chart;
  chart.title = title;
  chart.x_label = "s on the line [m]";
  chart.x_min = 0.0;
  chart.x_max = length_m;
  chart.band_label = "corner (measured speed minimum ± 25 m)";
  if (!laps.empty() && laps.front().model != nullptr) {
    for (const auto& c : laps.front().model->corners) {
      chart.bands.push_back({std::max(0.0, c.s_m - 25.0), std::min(length_m, c.s_m + 25.0), ""});
    }
  }
  auto series = [](const std::string& label, const std::vector<double>& s,
                   const std::vector<double>& v_mps, const std::string& color, bool dashed) {
    svg::Series ser;
    ser.label = label;
    ser.x = s;
    for (double v : v_mps) ser.y.push_back(v * kKphPerMps);
    ser.color = color;
    ser.dashed = dashed;
    return ser;
  };
  for (const auto& lap : laps) {
    if (lap.model == nullptr) continue;
    const auto& m = *lap.model;
    svg::Panel v{"v [km/h], " + lap.label, {}, {}, {}, 220.0, {}};
    v.series.push_back(series("measured (" + fmt::format("{:.3f}", m.lap_time_measured_s) + " s)",
                              m.s_m, m.measured_mps, "#000000", false));
    if (lap.start != nullptr) {
      v.series.push_back(
          series("start car (" + fmt::format("{:.3f}", lap.start->lap_time_model_s) + " s)",
                 lap.start->s_m, lap.start->model_mps, "#999999", true));
    }
    v.series.push_back(
        series(lap.model_label + " (" + fmt::format("{:.3f}", m.lap_time_model_s) + " s)", m.s_m,
               m.model_mps, "#0072B2", false));
    svg::Panel diff{"model − measured [km/h]", {}, {}, {}, 120.0, {0.0}};
    auto delta = [&](const ident::LapComparison& c, const std::string& label,
                     const std::string& color, bool dashed) {
      std::vector<double> dv(std::min(c.model_mps.size(), c.measured_mps.size()));
      for (std::size_t i = 0; i < dv.size(); ++i) dv[i] = c.model_mps[i] - c.measured_mps[i];
      svg::Series ser = series(label, c.s_m, dv, color, dashed);
      ser.x.resize(ser.y.size());
      return ser;
    };
    if (lap.start != nullptr)
      diff.series.push_back(delta(*lap.start, "start car", "#999999", true));
    diff.series.push_back(delta(m, lap.model_label, "#0072B2", false));
    chart.panels.push_back(std::move(v));
    chart.panels.push_back(std::move(diff));
  }
  return chart;
}

svg::Chart car_fit_gg_chart(const std::string& title, const engine::Car& car, double mass_kg,
                            const std::vector<ident::ForcePoints>& points) {
  svg::Chart chart;
  chart.title = title + " (m = " + fmt::format("{:.6g}", mass_kg) + " kg)";
  chart.x_label = "|lateral| [g]";
  chart.width_px = 720.0;
  const double weight_n = mass_kg * car.gravity_mps2;
  const double speeds_mps[] = {20.0, 40.0, 60.0, 80.0};
  const char* const colours[] = {"#009E73", "#0072B2", "#E69F00", "#D55E00"};
  svg::Panel panel{"longitudinal [g] (> 0 traction)", {}, {}, {}, 560.0, {0.0}};
  // Force points by speed band, each band's colour that of its envelope curve.
  for (std::size_t b = 0; b < 4; ++b) {
    const double lo = b == 0 ? 0.0 : 0.5 * (speeds_mps[b - 1] + speeds_mps[b]);
    const double hi = b == 3 ? 1e9 : 0.5 * (speeds_mps[b] + speeds_mps[b + 1]);
    svg::Series s;
    s.label = "measured, " + fmt::format("{:.0f}", lo * kKphPerMps) + "-" +
              (b == 3 ? std::string("") : fmt::format("{:.0f}", hi * kKphPerMps)) + " km/h";
    s.color = colours[b];
    s.markers = true;
    s.line = false;
    for (const auto& p : points) {
      const std::size_t n = std::min({p.v_mps.size(), p.lateral_n.size(), p.longitudinal_n.size()});
      for (std::size_t i = 0; i < n; ++i) {
        if (p.v_mps[i] < lo || p.v_mps[i] >= hi) continue;
        s.x.push_back(std::abs(p.lateral_n[i]) / weight_n);
        s.y.push_back(p.longitudinal_n[i] / weight_n);
      }
    }
    if (!s.x.empty()) panel.series.push_back(std::move(s));
  }
  // The envelope (48)-(50): traction half-ellipse above, braking below, at each speed.
  for (std::size_t b = 0; b < 4; ++b) {
    const double v = speeds_mps[b];
    const double lat =
        engine::physics::envelope_force_n(car.lateral, v, mass_kg, car.mass_nominal_kg);
    const double tra =
        engine::physics::envelope_force_n(car.traction, v, mass_kg, car.mass_nominal_kg);
    const double brk =
        engine::physics::envelope_force_n(car.braking, v, mass_kg, car.mass_nominal_kg);
    svg::Series e;
    e.label = "envelope at " + fmt::format("{:.0f}", v * kKphPerMps) + " km/h";
    e.color = colours[b];
    e.width_px = 1.8;
    constexpr int kSteps = 90;
    for (int k = -kSteps; k <= kSteps; ++k) {
      const double angle =
          0.5 * std::numbers::pi * static_cast<double>(k) / kSteps;  // -90..90 degrees
      const double lon = std::sin(angle) * (angle >= 0.0 ? tra : brk);
      e.x.push_back(std::cos(angle) * lat / weight_n);
      e.y.push_back(lon / weight_n);
    }
    panel.series.push_back(std::move(e));
  }
  chart.x_min = 0.0;
  chart.panels.push_back(std::move(panel));
  return chart;
}

std::filesystem::path gg_plot_path(const std::filesystem::path& plot_path) {
  auto out = plot_path;
  out.replace_filename(plot_path.stem().string() + "-gg" + plot_path.extension().string());
  return out;
}

}  // namespace pitwall::api
