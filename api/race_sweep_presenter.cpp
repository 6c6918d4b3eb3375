// pitwall sweep's report: the race time at each fuel load of the range, the optimum and the
// cost of a fuel load 5 % off it (Fig. 13).
#include <fmt/format.h>
#include <cmath>

#include "api/race_plots.hpp"
#include "api/race_presenters.hpp"
#include "api/race_report.hpp"
#include "api/table_view.hpp"

namespace pitwall::api {
namespace {

using nlohmann::json;

// A point of the curve; vs_optimum_* are its race time over the optimum's (null without one).
json point_json(const engine::FuelSweepPoint& p, double optimal_race_time_s) {
  const bool ok = std::isfinite(p.race_time_s) && std::isfinite(optimal_race_time_s);
  return {
      {"fuel_load_kg", p.fuel_load_kg},
      {"status", engine::race_status_name(p.status)},
      {"race_time_s", finite_or_null(p.race_time_s)},
      {"vs_optimum_s", ok ? json(p.race_time_s - optimal_race_time_s) : json()},
      {"vs_optimum_pct", ok ? json(100.0 * (p.race_time_s / optimal_race_time_s - 1.0)) : json()},
      {"iterations", p.iterations},
      {"wall_time_s", p.wall_time_s}};
}

json sensitivity_json(const std::optional<engine::FuelLoadSensitivity>& c) {
  if (!c) return nullptr;
  return {{"minus_5pct_fuel_kg", c->minus_5pct_fuel_kg},
          {"minus_5pct_cost_s", finite_or_null(c->minus_5pct_cost_s)},
          {"minus_5pct_cost_pct", finite_or_null(c->minus_5pct_cost_pct)},
          {"plus_5pct_fuel_kg", c->plus_5pct_fuel_kg},
          {"plus_5pct_cost_s", finite_or_null(c->plus_5pct_cost_s)},
          {"plus_5pct_cost_pct", finite_or_null(c->plus_5pct_cost_pct)}};
}

}  // namespace

namespace {

// What to make of an optimum at an end of the range: at the rules' or the tank's limit it is
// the answer (more fuel is not allowed), at the least fuel that finishes too (less does not
// finish); at an end the user chose, the range should be widened. Empty: inside the range.
std::string sweep_advice(const SweepResult& r) {
  const engine::FuelSweepResult& sweep = r.sweep;
  const double limit = r.race.fuel_load_max_kg, to = r.options.fuel_max_kg;
  const double least = sweep.minimum_fuel_load_kg, from = r.options.fuel_min_kg;
  const auto kg = [](double v) { return fmt::format("{:.2f} kg", v); };
  switch (sweep.optimum_edge) {
    case engine::SweepEdge::kInside:
      return {};
    case engine::SweepEdge::kUpper:
      if (to >= limit - 1e-6)
        return "the maximum allowed fuel load (" + kg(limit) +
               ") is optimal: the race is fastest with all the fuel the rules and the tank allow";
      return "the best fuel load is at the top of the range (" + kg(to) +
             "): widen it, up to the " + kg(limit) + " allowed";
    case engine::SweepEdge::kLower:
      if (std::isfinite(least) && from <= least + 0.1 + 1e-9)
        return "the least fuel load that finishes (" + kg(least) + ") is optimal";
      return "the best fuel load is at the bottom of the range (" + kg(from) + "): widen it" +
             (std::isfinite(least) ? ", down to the " + kg(least) + " that finishes" : "");
  }
  return {};
}

}  // namespace

Report sweep_report(const SweepResult& r) {
  const engine::FuelSweepResult& sweep = r.sweep;
  Report report;
  json& d = report.document;
  d = r.race.header;
  d.erase("fuel_load_kg");
  d.erase("fuel_load_source");
  json points = json::array(), refinement = json::array();
  for (const auto& p : sweep.points) points.push_back(point_json(p, sweep.optimal_race_time_s));
  for (const auto& p : sweep.refinement)
    refinement.push_back(point_json(p, sweep.optimal_race_time_s));
  const bool found = std::isfinite(sweep.optimal_race_time_s);
  d["sweep"] = {{"from_kg", r.options.fuel_min_kg},
                {"to_kg", r.options.fuel_max_kg},
                {"points", r.options.points},
                {"refine", r.options.refine},
                {"refine_tolerance_kg", r.options.refine_tolerance_kg}};
  d["points"] = points;
  d["refinement"] = refinement;
  d["solves"] = sweep.points.size() + sweep.refinement.size();
  d["minimum_fuel_load_kg"] = finite_or_null(sweep.minimum_fuel_load_kg);
  d["maximum_fuel_load_kg"] = finite_or_null(sweep.maximum_fuel_load_kg);
  d["optimal_fuel_load_kg"] = finite_or_null(sweep.optimal_fuel_load_kg);
  d["optimal_race_time_s"] = finite_or_null(sweep.optimal_race_time_s);
  d["optimum_at_edge"] = sweep.optimum_at_edge;
  d["optimum_edge"] = sweep.optimum_edge == engine::SweepEdge::kUpper   ? json("upper")
                      : sweep.optimum_edge == engine::SweepEdge::kLower ? json("lower")
                                                                        : json();
  d["advice"] = sweep_advice(r);
  d["sensitivity"] = sensitivity_json(r.sensitivity);
  d["warnings"] = sweep.warnings;
  d["wall_time_s"] = sweep.wall_time_s;
  d["ok"] = found;
  std::string failure;
  if (!found)
    failure = std::isfinite(sweep.minimum_fuel_load_kg)
                  ? "no fuel load of the range gave a race plan (the least fuel load that "
                    "finishes is " +
                        fmt::format("{:.3f}", sweep.minimum_fuel_load_kg) + " kg)"
                  : "no fuel load finishes the race on these maps";
  d["failure"] = failure;

  report.tables.push_back(array_view("race time against the fuel load (paper Fig. 13)", d,
                                     "/points",
                                     {{"fuel_load_kg", at("/points/{i}/fuel_load_kg")},
                                      {"status", at("/points/{i}/status")},
                                      {"race_time_s", at("/points/{i}/race_time_s")},
                                      {"vs_optimum_s", at("/points/{i}/vs_optimum_s")},
                                      {"vs_optimum_pct", at("/points/{i}/vs_optimum_pct")},
                                      {"iterations", at("/points/{i}/iterations")}}));
  report.tables.back().name = "points";
  std::vector<std::vector<Cell>> rows = {
      {text("optimal_fuel_load_kg"), at("/optimal_fuel_load_kg")},
      {text("optimal_race_time_s"), at("/optimal_race_time_s")},
      {text("minimum_fuel_load_kg (finishes)"), at("/minimum_fuel_load_kg")},
      {text("optimum_at_edge"), at("/optimum_at_edge")},
  };
  if (found) {
    rows.push_back({text("cost of -5 % fuel, s"), at("/sensitivity/minus_5pct_cost_s")});
    rows.push_back({text("cost of +5 % fuel, s"), at("/sensitivity/plus_5pct_cost_s")});
  }
  rows.push_back({text("solves"), at("/solves")});
  rows.push_back({text("wall_time_s"), at("/wall_time_s")});
  report.tables.push_back(rows_view("optimum", d, {"quantity", "value"}, rows));
  report.tables.back().name = "optimum";

  add_race_notes(r.race, report);
  report.notes.pop_back();  // the fuel load note: the sweep varies it
  for (const auto& w : sweep.warnings) report.notes.push_back("warning: " + w);
  if (const std::string advice = sweep_advice(r); !advice.empty()) report.notes.push_back(advice);
  return report;
}

void write_sweep_plot(const SweepResult& r, const std::string& file, Report& report) {
  if (file.empty()) return;
  const RaceBase& base = r.race.base;
  write_plot(sweep_chart("Race time against fuel load (paper Fig. 13), " + base.track + ", " +
                             std::to_string(r.race.setup.laps) + " laps",
                         r.sweep),
             file, base.fields.plot, report);
}

}  // namespace pitwall::api
