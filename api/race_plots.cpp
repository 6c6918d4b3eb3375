#include "api/race_plots.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pitwall::api {
namespace {

constexpr double kMj = 1e-6;
const char* const kFirst = "#0072B2";   // optimal / MPC
const char* const kSecond = "#D55E00";  // heuristic / non-causal
const char* const kDiff = "#009E73";

std::vector<double> lap_numbers(const engine::RacePlan& p) {
  std::vector<double> x;
  for (const auto& l : p.laps) x.push_back(l.lap);
  return x;
}

template <class F>
std::vector<double> per_lap(const engine::RacePlan& p, F f) {
  std::vector<double> y;
  for (const auto& l : p.laps) y.push_back(f(l));
  return y;
}

// E_b at the start of every lap and after the last: N + 1 points at x = 1..N+1.
svg::Series battery_series(const std::string& label, const engine::RacePlan& p,
                           const std::string& color, bool dashed) {
  svg::Series s{label, {}, {}, color, dashed};
  for (const auto& l : p.laps) {
    s.x.push_back(l.lap);
    s.y.push_back(l.battery_j * kMj);
  }
  if (!p.laps.empty()) {
    s.x.push_back(p.laps.back().lap + 1);
    s.y.push_back(p.final_battery_j * kMj);
  }
  return s;
}

svg::Series series(const std::string& label, std::vector<double> x, std::vector<double> y,
                   const std::string& color, bool dashed = false) {
  svg::Series s;
  s.label = label;
  s.x = std::move(x);
  s.y = std::move(y);
  s.color = color;
  s.dashed = dashed;
  s.markers = s.x.size() <= 80;
  return s;
}

svg::Panel panel(const std::string& label, std::vector<svg::Series> s, bool zero_line = false) {
  svg::Panel p;
  p.y_label = label;
  p.series = std::move(s);
  p.height_px = 120.0;
  if (zero_line) p.h_lines.push_back(0.0);
  return p;
}

// ΔT_race after each lap, x = 0..N (eq. 68: the first entry is 0, before lap 1).
svg::Series race_diff_series(const std::string& label, const engine::RacePlan& x,
                             const engine::PlanComparison& c) {
  std::vector<double> xs, ys;
  const int first = x.laps.empty() ? 1 : x.laps.front().lap;
  for (std::size_t i = 0; i < c.race_time_diff_s.size(); ++i) {
    xs.push_back(first - 1 + static_cast<double>(i));
    ys.push_back(c.race_time_diff_s[i]);
  }
  return series(label, xs, ys, kDiff);
}

// A pit stop between its in-lap L and out-lap L + 1: a narrow band at L + 0.5.
svg::Band pit_band(int in_lap) {
  return {in_lap + 0.42, in_lap + 0.58, "#b0b0b0"};
}

}  // namespace

svg::Chart plan_chart(const std::string& title, const engine::RacePlan& optimal,
                      const engine::RacePlan& heuristic, const engine::PlanComparison& diff,
                      const std::vector<int>& pit_laps) {
  svg::Chart c;
  c.title = title;
  c.x_label = "lap";
  const auto x = lap_numbers(optimal);
  auto fuel = [](const engine::PlanLap& l) { return l.fuel_j * kMj; };
  auto battery = [](const engine::PlanLap& l) { return l.battery_delta_j * kMj; };
  c.panels.push_back(
      panel("ΔE_f [MJ]", {series("optimal (Problem 1)", x, per_lap(optimal, fuel), kFirst),
                          series("heuristic (69)", x, per_lap(heuristic, fuel), kSecond, true)}));
  c.panels.push_back(panel("ΔE_b [MJ]",
                           {series("optimal", x, per_lap(optimal, battery), kFirst),
                            series("heuristic", x, per_lap(heuristic, battery), kSecond, true)},
                           true));
  c.panels.push_back(panel("E_b [MJ]", {battery_series("optimal", optimal, kFirst, false),
                                        battery_series("heuristic", heuristic, kSecond, true)}));
  c.panels.push_back(
      panel("Δm [kg]", {series("heuristic - optimal", x, diff.mass_diff_kg, kDiff)}, true));
  c.panels.push_back(
      panel("ΔT_lap [s]", {series("heuristic - optimal", x, diff.lap_time_diff_s, kDiff)}, true));
  c.panels.push_back(panel("ΔT_race [s]",
                           {race_diff_series("heuristic - optimal, after the lap", optimal, diff)},
                           true));
  for (int p : pit_laps) c.bands.push_back(pit_band(p));
  if (!pit_laps.empty()) c.band_label = "pit stop";
  return c;
}

svg::Chart sweep_chart(const std::string& title, const engine::FuelSweepResult& sweep) {
  svg::Chart c;
  c.title = title;
  c.x_label = "fuel load m_f [kg]";
  std::vector<double> x, y, rx, ry, px, py;
  for (const auto& p : sweep.points) {
    x.push_back(p.fuel_load_kg);
    y.push_back(p.race_time_s);  // NaN (not finished) breaks the line
  }
  for (const auto& p : sweep.refinement) {
    rx.push_back(p.fuel_load_kg);
    ry.push_back(p.race_time_s);
  }
  const double best = sweep.optimal_race_time_s;
  for (std::size_t i = 0; i < x.size(); ++i) {
    px.push_back(x[i]);
    py.push_back(std::isfinite(best) ? 100.0 * (y[i] / best - 1.0)
                                     : std::numeric_limits<double>::quiet_NaN());
  }
  auto grid = series("Problem 1 per fuel load", x, y, kFirst);
  grid.markers = true;
  auto refine = series("golden-section refinement", rx, ry, kSecond);
  refine.markers = true;
  refine.line = false;
  std::vector<svg::Series> top{grid, refine};
  if (std::isfinite(best)) {
    auto opt = series("optimum", {sweep.optimal_fuel_load_kg}, {best}, "#000000");
    opt.markers = true;
    opt.line = false;
    top.push_back(opt);
  }
  c.panels.push_back(panel("T_race [s]", top));
  c.panels.back().height_px = 220.0;
  auto rel = series("T_race / T_race,opt - 1", px, py, kFirst);
  rel.markers = true;
  c.panels.push_back(panel("ΔT_race [%]", {rel}, true));
  c.panels.back().height_px = 160.0;
  if (!x.empty()) {
    c.x_min = x.front();
    c.x_max = x.back();
  }
  if (std::isfinite(sweep.minimum_fuel_load_kg) && !x.empty() &&
      sweep.minimum_fuel_load_kg > x.front()) {
    c.bands.push_back({x.front(), std::min(sweep.minimum_fuel_load_kg, x.back()), {}});
    c.band_label = "cannot finish";
  }
  return c;
}

svg::Chart simulation_chart(const std::string& title, const engine::SimulationResult& r,
                            const engine::SimulationScenario& scenario) {
  svg::Chart c;
  c.title = title;
  c.x_label = "lap";
  const auto x = lap_numbers(r.mpc);
  auto fuel = [](const engine::PlanLap& l) { return l.fuel_j * kMj; };
  auto battery = [](const engine::PlanLap& l) { return l.battery_delta_j * kMj; };
  c.panels.push_back(
      panel("ΔE_f [MJ]", {series("MPC (Problem 3 each lap)", x, per_lap(r.mpc, fuel), kFirst),
                          series("non-causal (Problem 1)", lap_numbers(r.non_causal),
                                 per_lap(r.non_causal, fuel), kSecond, true)}));
  c.panels.push_back(panel("ΔE_b [MJ]",
                           {series("MPC", x, per_lap(r.mpc, battery), kFirst),
                            series("non-causal", lap_numbers(r.non_causal),
                                   per_lap(r.non_causal, battery), kSecond, true)},
                           true));
  c.panels.push_back(
      panel("E_b [MJ]", {battery_series("MPC", r.mpc, kFirst, false),
                         battery_series("non-causal", r.non_causal, kSecond, true)}));
  if (r.comparison.lap_time_diff_s.size() == x.size()) {
    c.panels.push_back(panel(
        "ΔT_lap [s]", {series("non-causal - MPC", x, r.comparison.lap_time_diff_s, kDiff)}, true));
    c.panels.push_back(
        panel("ΔT_race [s]",
              {race_diff_series("non-causal - MPC, after the lap", r.mpc, r.comparison)}, true));
  }
  for (const auto& o : scenario.overrides) c.bands.push_back({o.lap - 0.5, o.lap + 0.5, {}});
  for (const auto& p : scenario.pit_stops) c.bands.push_back(pit_band(p.in_lap));
  for (const auto& s : scenario.safety_cars)
    c.bands.push_back({s.first_lap - 0.5, s.last_lap + 0.5, "#f3e3b0"});
  for (const auto& o : scenario.overtakes)
    c.bands.push_back({o.first_lap - 0.5, o.last_lap + 0.5, "#d8c8f0"});
  if (!c.bands.empty())
    c.band_label =
        "driver override (grey), pit stop (line), safety car (yellow), Overtake (violet)";
  return c;
}

}  // namespace pitwall::api
