#pragma once
// The fuel-load study of §VI-D (Fig. 13): Problem 1 over a range of fuel loads m_f, each solve
// warm-started from its neighbour, the race-time curve, and its minimum refined by golden-section
// search to a given tolerance. A fuel load too small to finish is a point of the curve with
// status infeasible (and the least fuel load that finishes is reported), not an error.
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "engine/model/limits.hpp"
#include "engine/race/race_solver.hpp"

namespace pitwall::engine {

struct FuelSweepOptions {
  double fuel_min_kg = 0.0;
  double fuel_max_kg = 0.0;
  int points = 21;                   // evenly spaced, both ends included
  bool refine = true;                // golden-section search around the best point
  double refine_tolerance_kg = 0.1;  // the bracket's final width

  // Every value outside fuel_sweep_limit_table() (engine/race/race_limits.hpp); the range
  // against the race is sweep_fuel_load's check.
  std::vector<FieldProblem> problems(const FieldNamer& namer = {}) const;
};

struct FuelSweepPoint {
  double fuel_load_kg = 0.0;
  RaceStatus status = RaceStatus::kNumericalFailure;
  double race_time_s = std::numeric_limits<double>::quiet_NaN();  // NaN unless solved
  int iterations = 0;
  double wall_time_s = 0.0;
};

// Where the best grid point lies: inside the range, or at its lower end (its first point, or
// the first that finishes), or at its upper end.
enum class SweepEdge { kInside, kLower, kUpper };

struct FuelSweepResult {
  std::vector<FuelSweepPoint> points;      // the grid, ascending fuel load
  std::vector<FuelSweepPoint> refinement;  // the golden-section evaluations, in order
  // The fuel loads with which the maps can finish the race (finishing_fuel_load_range: exact,
  // whatever sets them), NaN when none does. Grid points outside are infeasible points.
  double minimum_fuel_load_kg = std::numeric_limits<double>::quiet_NaN();
  double maximum_fuel_load_kg = std::numeric_limits<double>::quiet_NaN();
  double optimal_fuel_load_kg = std::numeric_limits<double>::quiet_NaN();
  double optimal_race_time_s = std::numeric_limits<double>::quiet_NaN();
  bool optimum_at_edge = false;  // the best grid point is an end of the range
  SweepEdge optimum_edge = SweepEdge::kInside;
  RaceSolution optimum;  // Problem 1 at optimal_fuel_load_kg
  std::vector<std::string> warnings;
  double wall_time_s = 0.0;
};

// `base` supplies everything but the fuel load. Throws InputError naming "sweep.fuel_min_kg",
// "sweep.fuel_max_kg", "sweep.points", "sweep.refine_tolerance_kg" (a range that is empty,
// negative, above base.fuel_load_max_kg, or whose top puts the car above the first lap's map
// mass range) and base's fields. A range reaching below the least fuel load that finishes (even
// below the first lap's map mass range) is not an error: those points are infeasible.
FuelSweepResult sweep_fuel_load(const RaceProblem& base, const FuelSweepOptions& sweep,
                                const RaceOptions& options = {});

// The race time of the sweep's grid at a fuel load, linear between neighbouring points; NaN
// outside the grid or next to a point without a race time.
double sweep_race_time_at_s(const FuelSweepResult& sweep, double fuel_load_kg);

// Fig. 13's reading: what a fuel load 5 % below and 5 % above the optimal one costs in race time
// (sweep_race_time_at_s against the optimum; NaN where the grid does not reach).
struct FuelLoadSensitivity {
  double minus_5pct_fuel_kg = 0.0;
  double minus_5pct_cost_s = 0.0;
  double minus_5pct_cost_pct = 0.0;
  double plus_5pct_fuel_kg = 0.0;
  double plus_5pct_cost_s = 0.0;
  double plus_5pct_cost_pct = 0.0;
};
// nullopt when the sweep found no optimum.
std::optional<FuelLoadSensitivity> fuel_load_sensitivity(const FuelSweepResult& sweep);

}  // namespace pitwall::engine
