#include "engine/race/fuel_sweep.hpp"

#include <chrono>
#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "engine/model/error.hpp"
#include "engine/model/golden_section.hpp"
#include "engine/race/race_bounds.hpp"
#include "engine/race/race_feasibility.hpp"
#include "engine/race/race_limits.hpp"

namespace pitwall::engine {
namespace {

void validate_sweep(const RaceProblem& base, const FuelSweepOptions& s) {
  // Each value against its row of fuel_sweep_limit_table(), named "sweep.<field>"; then the
  // relations, between values that are valid on their own (one bad value, one problem).
  std::vector<FieldProblem> out = s.problems([](const std::string& field) {
    return std::optional<FieldName>(FieldName{"sweep." + field, field, 1.0});
  });
  const auto& table = fuel_sweep_limit_table();
  if (within_limits(table, s, "fuel_min_kg") && within_limits(table, s, "fuel_max_kg")) {
    if (s.fuel_max_kg <= s.fuel_min_kg)
      out.push_back({"sweep.fuel_max_kg",
                     "must exceed fuel_min_kg, got " + fmt::format("{:.5g}", s.fuel_max_kg),
                     "> " + fmt::format("{:.5g}", s.fuel_min_kg) + " kg"});
    else if (s.fuel_max_kg > base.fuel_load_max_kg)
      out.push_back(
          {"sweep.fuel_max_kg",
           fmt::format("{:.5g}", s.fuel_max_kg) + " kg exceeds the tank capacity / fuel allowance",
           "<= " + fmt::format("{:.5g}", base.fuel_load_max_kg) + " kg"});
  }
  if (!out.empty()) throw InputError(out);
  if (base.laps.empty() || !base.laps.front().model) validate_race_problem(base);
  // Above the first lap's map mass range the map has no data: bad input. Below the least fuel
  // load that finishes (exact, whatever sets it) the points are part of the curve, infeasible.
  const InputRange& mr = base.laps.front().model->ranges().mass_kg;
  if (base.car_mass_kg + s.fuel_max_kg > mr.max && !mr.contains(base.car_mass_kg + s.fuel_max_kg))
    out.push_back(
        {"sweep.fuel_max_kg",
         "car mass " + fmt::format("{:.5g}", base.car_mass_kg) + " kg + fuel " +
             fmt::format("{:.5g}", s.fuel_max_kg) + " kg is above the map's mass range " +
             race::interval(fmt::format("{:.5g}", mr.min), fmt::format("{:.5g}", mr.max), " kg"),
         "<= " + fmt::format("{:.5g}", mr.max - base.car_mass_kg) + " kg"});
  if (!out.empty()) throw InputError(out);
}

}  // namespace

FuelSweepResult sweep_fuel_load(const RaceProblem& base, const FuelSweepOptions& sweep,
                                const RaceOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  validate_sweep(base, sweep);
  FuelSweepResult out;
  RaceProblem p = base;
  p.fuel_load_kg = sweep.fuel_max_kg;
  validate_race_problem(p, "sweep.", /*check_fuel_load=*/false);
  const FuelLoadRange finish = finishing_fuel_load_range(p);
  out.minimum_fuel_load_kg = finish.min_kg;
  out.maximum_fuel_load_kg = finish.max_kg;

  RaceWarmStart warm;  // from the last solved point
  auto solve_at = [&](double fuel_kg, RaceSolution* keep) {
    FuelSweepPoint pt;
    pt.fuel_load_kg = fuel_kg;
    if (!finish.contains(fuel_kg)) {  // cannot finish: no solve (the problem may not validate)
      pt.status = RaceStatus::kInfeasible;
      return pt;
    }
    p.fuel_load_kg = fuel_kg;
    RaceSolution s = solve_race(p, options, warm.empty() ? nullptr : &warm);
    pt.status = s.status;
    pt.iterations = s.diagnostics.iterations;
    pt.wall_time_s = s.diagnostics.wall_time_s;
    if (s.ok()) {
      pt.race_time_s = s.plan.race_time_s;
      warm = s.warm;
      if (keep != nullptr) *keep = std::move(s);
    } else if (s.status != RaceStatus::kInfeasible) {
      out.warnings.push_back("m_f = " + fmt::format("{:.5g}", fuel_kg) +
                             " kg: " + race_status_name(s.status) + ": " + s.reason);
    }
    return pt;
  };

  int best = -1;
  std::vector<RaceWarmStart> grid_warm(sweep.points);
  for (int j = 0; j < sweep.points; ++j) {
    const double f =
        sweep.fuel_min_kg + (sweep.fuel_max_kg - sweep.fuel_min_kg) * j / (sweep.points - 1);
    out.points.push_back(solve_at(f, nullptr));
    grid_warm[j] = warm;
    const FuelSweepPoint& pt = out.points.back();
    if (std::isfinite(pt.race_time_s) &&
        (best < 0 || pt.race_time_s < out.points[best].race_time_s))
      best = j;
  }
  if (best < 0) {
    out.warnings.push_back(
        finish.empty() ? std::string("no fuel load finishes the race on these maps")
                       : "no fuel load of the range finishes the race; the least that does is " +
                             fmt::format("{:.5g}", out.minimum_fuel_load_kg) + " kg");
    out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }
  out.optimum_edge = best == sweep.points - 1 ? SweepEdge::kUpper
                     : best == 0 || !std::isfinite(out.points[best - 1].race_time_s)
                         ? SweepEdge::kLower
                         : SweepEdge::kInside;
  out.optimum_at_edge = out.optimum_edge != SweepEdge::kInside;
  out.optimal_fuel_load_kg = out.points[best].fuel_load_kg;
  out.optimal_race_time_s = out.points[best].race_time_s;

  if (sweep.refine) {
    // Golden section on the bracket of the best grid point's neighbours (the feasible part).
    const double step = (sweep.fuel_max_kg - sweep.fuel_min_kg) / (sweep.points - 1);
    double a = std::max(out.points[best].fuel_load_kg - step, sweep.fuel_min_kg);
    if (std::isfinite(out.minimum_fuel_load_kg)) a = std::max(a, out.minimum_fuel_load_kg);
    double b = std::min(out.points[best].fuel_load_kg + step, sweep.fuel_max_kg);
    auto value = [&](double f) {
      out.refinement.push_back(solve_at(f, nullptr));
      const double t = out.refinement.back().race_time_s;
      if (std::isfinite(t) && t < out.optimal_race_time_s) {
        out.optimal_race_time_s = t;
        out.optimal_fuel_load_kg = f;
      }
      return std::isfinite(t) ? t : std::numeric_limits<double>::infinity();
    };
    warm = grid_warm[best];  // the refinement chain starts from the best grid point
    // The best value seen is kept by `value` itself; the bracket's midpoint is not needed.
    golden_section_minimum(value, a, b, sweep.refine_tolerance_kg);
  }
  // The plan at the optimum (a warm re-solve).
  p.fuel_load_kg = out.optimal_fuel_load_kg;
  out.optimum = solve_race(p, options, warm.empty() ? nullptr : &warm);
  if (out.optimum.ok() && out.optimum.plan.race_time_s > out.optimal_race_time_s + 1e-6)
    out.warnings.push_back(
        "the re-solve at the optimum found a plan " +
        fmt::format("{:.5g}", out.optimum.plan.race_time_s - out.optimal_race_time_s) +
        " s slower (another local optimum of the map)");
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

double sweep_race_time_at_s(const FuelSweepResult& sweep, double kg) {
  for (std::size_t i = 1; i < sweep.points.size(); ++i) {
    const FuelSweepPoint& a = sweep.points[i - 1];
    const FuelSweepPoint& b = sweep.points[i];
    if (kg >= a.fuel_load_kg && kg <= b.fuel_load_kg) {
      const double t = (kg - a.fuel_load_kg) / (b.fuel_load_kg - a.fuel_load_kg);
      return a.race_time_s + t * (b.race_time_s - a.race_time_s);
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

std::optional<FuelLoadSensitivity> fuel_load_sensitivity(const FuelSweepResult& sweep) {
  if (!std::isfinite(sweep.optimal_race_time_s)) return std::nullopt;
  const double best = sweep.optimal_race_time_s, m = sweep.optimal_fuel_load_kg;
  const double lo = sweep_race_time_at_s(sweep, 0.95 * m);
  const double hi = sweep_race_time_at_s(sweep, 1.05 * m);
  FuelLoadSensitivity out;
  out.minus_5pct_fuel_kg = 0.95 * m;
  out.minus_5pct_cost_s = lo - best;
  out.minus_5pct_cost_pct = 100.0 * (lo / best - 1.0);
  out.plus_5pct_fuel_kg = 1.05 * m;
  out.plus_5pct_cost_s = hi - best;
  out.plus_5pct_cost_pct = 100.0 * (hi / best - 1.0);
  return out;
}

}  // namespace pitwall::engine
