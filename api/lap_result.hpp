#pragma once
// The typed result of the lap use case (api/lap_use_case.hpp, compute_lap): the resolved inputs,
// the engine's problems and solutions (or the QSS lap) and the per-lap quantities derived from
// them. The presenter (api/lap_presenter.hpp) turns it into the report's document and tables;
// nothing here is formatted for a front end except the notes.
#include <optional>
#include <string>
#include <vector>

#include "api/lap_resolve.hpp"
#include "engine/analysis/lap_analysis.hpp"
#include "engine/lap/lap_problem.hpp"
#include "engine/lap/lap_solution.hpp"
#include "engine/model/car.hpp"
#include "engine/model/regulations.hpp"
#include "engine/model/track.hpp"
#include "engine/qss/qss.hpp"

namespace pitwall::api {

// The QSS lap: full power, unlimited energy (engine/qss).
struct QssLapResult {
  engine::Track track;
  engine::Car car;
  engine::Regulations rules;
  double mass_kg = 0.0;  // requested, or the nominal lap's (car + half the race fuel)
  engine::QssResult qss;
  double fuel_kg = 0.0;                        // fuel_j / H_lhv
  std::optional<double> min_corner_speed_mps;  // the slowest apex; none on a lap without one
};

// One solved nlp lap (Problem 2) and what is derived from its solution. The speeds and the lift
// and coast are nullopt unless the solve converged.
struct SolvedLap {
  engine::LapSolution solution;
  double fuel_kg = 0.0;  // energy.fuel_j / H_lhv
  std::optional<double> top_speed_kph;
  std::optional<double> average_speed_kph;
  std::optional<double> lift_and_coast_m;  // engine::lift_and_coast_m
  // engine::full_power_distances: at full fuel power, and at full power while harvesting.
  std::optional<double> full_power_m;
  std::optional<double> full_power_harvest_m;
};

// The nlp lap: the request resolved into problems (api/lap_resolve.hpp), the lap and the
// optional compare lap solved, and the main lap's corners (engine::lap_corners; none unless it
// converged).
struct NlpLapResult {
  ResolvedLap resolved;
  SolvedLap lap;
  std::optional<SolvedLap> compare;
  std::vector<engine::LapCorner> corners;
};

// The plot a request asked for (nlp only): written when every lap converged.
struct LapPlotResult {
  std::string file;
  bool written = false;
};

struct LapResult {
  std::string method;  // "nlp" | "qss": which of the two below is set
  std::optional<QssLapResult> qss;
  std::optional<NlpLapResult> nlp;
  std::optional<LapPlotResult> plot;
  bool trajectory_table = false;   // the request asked for the per-node table
  std::vector<std::string> notes;  // where the inputs came from, solver status, files written
};

}  // namespace pitwall::api
