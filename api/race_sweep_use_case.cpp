// pitwall sweep: the race time against the fuel load, Problem 1 at each load (Fig. 13).
#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <string>

#include "api/race_common.hpp"
#include "api/race_presenters.hpp"
#include "api/race_use_cases.hpp"
#include "engine/model/error.hpp"
#include "engine/race/fuel_sweep.hpp"
#include "engine/race/race_feasibility.hpp"
#include "engine/race/race_limits.hpp"

namespace pitwall::api {

using engine::InputError;
using engine::LapKind;

SweepResult compute_sweep(const SweepRequest& req) {
  RaceBase base = req.race;
  RaceFields& f = base.fields;
  return with_race_fields(f, [&] {
    const int n = race_laps(base);
    engine::RaceEvents events;
    events.pit_stops = pit_stops(req.pit_laps, n, f.pit_laps);
    // The count first: it is the request's own, and checking it costs nothing.
    const engine::FieldNamer points_namer = [&](const std::string&) {
      return std::optional<engine::FieldName>(engine::FieldName{f.points, "points", 1.0});
    };
    if (auto p =
            engine::limit_problem(engine::limit_named(engine::fuel_sweep_limit_table(), "points"),
                                  req.points, points_namer, "points"))
      throw InputError(std::vector<engine::FieldProblem>{std::move(*p)});
    // The race is resolved at the top of the range (errors about it name the range's end).
    std::map<LapKind, std::string> why;
    const auto kinds = kinds_of(events, why);
    RaceBase probe = base;
    probe.fuel_kg = req.to_kg;
    probe.fields.fuel_kg = f.to_kg;
    SweepResult r;
    r.race = resolve_race(probe, kinds, why);
    const double to = r.race.setup.fuel_load_kg;
    // The problem is built (and validated) where the first lap's map has data, so that a range
    // wholly below it still gives its infeasible points; the sweep sets each point's fuel load.
    engine::RaceSetup at_top = r.race.setup;
    const auto& mass = r.race.map_of(LapKind::kNormal)->model->ranges().mass_kg;
    at_top.fuel_load_kg =
        std::max(to, std::min(mass.min - at_top.car_mass_kg, at_top.fuel_load_max_kg));
    const engine::RaceProblem problem = engine::race_problem(at_top, events);
    // Default start: the least fuel load that finishes (rounded up to 0.1 kg, so that the first
    // point is not a vertex of the feasible set), else 85 % of the limit (none finishes: every
    // point says so).
    const double least = engine::finishing_fuel_load_range(problem).min_kg;
    const double from = req.from_kg.value_or(
        std::isfinite(least) ? std::ceil(least * 10.0 + 1e-9) / 10.0 : 0.85 * to);
    if (!(from < to))
      throw InputError(f.from_kg,
                       "the sweep's range is empty: " + fmt::format("{:.4g}", from) +
                           " kg is not below " + fmt::format("{:.4g}", to) + " kg",
                       "< " + fmt::format("{:.4g}", to) + " kg (--to-kg)");
    // A range starting below the least fuel load that finishes (even below the map's mass
    // range) is not an error: those points are infeasible, minimum_fuel_load_kg says where the
    // curve starts.
    r.options.fuel_min_kg = from;
    r.options.fuel_max_kg = to;
    r.options.points = req.points;
    r.options.refine = req.refine;
    r.options.refine_tolerance_kg = req.refine_tolerance_kg;
    r.sweep = engine::sweep_fuel_load(problem, r.options);
    // Fig. 13's reading: the cost of a fuel load 5 % off the optimum.
    r.sensitivity = engine::fuel_load_sensitivity(r.sweep);
    return r;
  });
}

Report sweep_fuel(const SweepRequest& req) {
  const SweepResult result = compute_sweep(req);
  Report report = sweep_report(result);
  write_sweep_plot(result, req.plot_file, report);
  return report;
}

}  // namespace pitwall::api
