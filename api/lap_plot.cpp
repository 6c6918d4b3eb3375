#include "api/lap_plot.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cstdio>
#include <optional>

#include "engine/analysis/lap_analysis.hpp"

namespace pitwall::api {
namespace {

constexpr double kMjPerJ = 1e-6;
constexpr double kKphPerMps = 3.6;
constexpr double kKwPerW = 1e-3;

}  // namespace

svg::Chart lap_plot_chart(const std::string& title, const engine::Track& track,
                          const std::vector<PlotLap>& laps) {
  svg::Chart chart;
  chart.title = title;
  chart.x_label = "s [m]";
  chart.x_min = 0.0;
  chart.x_max = track.length_m;
  chart.band_label = "corner / braking zone";
  if (laps.empty() || laps.front().solution == nullptr) return chart;
  const engine::LapSolution& first = *laps.front().solution;
  const auto& ft = first.trajectory;
  const std::vector<bool> corner = engine::corner_or_braking_mask(track, ft);
  chart.bands = svg::bands_from_mask(ft.s_m, corner, track.length_m);
  // Lift and coast of the first lap (as the report's lift_and_coast_m).
  const std::vector<bool> coast = engine::lift_and_coast_mask(track, ft);
  for (auto b : svg::bands_from_mask(ft.s_m, coast, track.length_m)) {
    b.color = "#f9c58d";
    b.label = "lift and coast (" + laps.front().label + ")";
    chart.bands.push_back(b);
  }

  // Node values, closed at s = S (periodic states; controls held, so the last is repeated).
  auto closed = [&](const std::vector<double>& y, double scale, std::optional<double> at_end) {
    std::vector<double> out;
    out.reserve(y.size() + 1);
    for (double v : y) out.push_back(v * scale);
    if (!y.empty()) out.push_back(at_end ? *at_end * scale : y.back() * scale);
    return out;
  };
  const std::vector<double> s = closed(first.trajectory.s_m, 1.0, track.length_m);
  const char* const colours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7"};

  svg::Panel v{"v [km/h]", {}, {}, {}, 170.0, {}};
  svg::Panel pe{"P_e [kW]", {}, {}, {}, 110.0, {0.0}};
  svg::Panel pk{"P_k [kW]", {}, {}, {}, 110.0, {0.0}};
  svg::Panel ph{"P_h [kW]", {}, {}, {}, 80.0, {0.0}};
  svg::Panel pb{"P_brk fric. [kW]", {}, {}, {}, 90.0, {0.0}};
  svg::Panel eb{"E_b [MJ]", {}, {}, {}, 110.0, {}};
  svg::Panel dt{"accumulated Δt [s]", {}, {}, {}, 110.0, {0.0}};
  for (std::size_t k = 0; k < laps.size(); ++k) {
    const engine::LapSolution& sol = *laps[k].solution;
    const auto& tr = sol.trajectory;
    const std::string c = colours[k % 4];
    const bool dashed = k > 0;
    auto series = [&](const std::string& label, std::vector<double> y) {
      svg::Series ser;
      ser.label = label;
      ser.x = s;
      ser.y = std::move(y);
      ser.color = c;
      ser.dashed = dashed;
      return ser;
    };
    const std::string label = laps[k].label + " (" + fmt::format("{:.3f}", sol.lap_time_s) + " s)";
    v.series.push_back(series(label, closed(tr.v_mps, kKphPerMps, tr.v_mps.front())));
    pe.series.push_back(series(laps[k].label, closed(tr.p_e_w, kKwPerW, std::nullopt)));
    pk.series.push_back(series(laps[k].label, closed(tr.p_k_w, kKwPerW, std::nullopt)));
    ph.series.push_back(series(laps[k].label, closed(tr.p_h_w, kKwPerW, std::nullopt)));
    std::vector<double> brake(tr.p_brake_front_w.size());
    for (std::size_t i = 0; i < brake.size(); ++i)
      brake[i] = tr.p_brake_front_w[i] + tr.p_brake_rear_w[i];
    pb.series.push_back(series(laps[k].label, closed(brake, kKwPerW, std::nullopt)));
    const double e_b_end_j = tr.e_b_j.empty() ? 0.0 : tr.e_b_j.front() + sol.energy.battery_delta_j;
    eb.series.push_back(series(laps[k].label, closed(tr.e_b_j, kMjPerJ, e_b_end_j)));
    if (k > 0) {
      const auto& t0 = first.trajectory.t_s;
      std::vector<double> diff(std::min(t0.size(), tr.t_s.size()));
      for (std::size_t i = 0; i < diff.size(); ++i) diff[i] = tr.t_s[i] - t0[i];
      diff.push_back(sol.lap_time_s - first.lap_time_s);
      svg::Series ser = series(laps[k].label + " − " + laps[0].label, std::move(diff));
      ser.x.resize(ser.y.size());
      dt.series.push_back(std::move(ser));
    }
  }
  chart.panels = {v, pe, pk, ph, pb, eb};
  if (laps.size() > 1) chart.panels.push_back(dt);
  return chart;
}

}  // namespace pitwall::api
