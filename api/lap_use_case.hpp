#pragma once
// The "lap" use case: one flying lap of a track with a car under a regulation set (pitwall lap
// and the server's lap endpoint). Two methods:
//   nlp (default): the minimum-lap-time problem (Duhr et al. 2023, Problem 2, engine/lap) at the
//        lap's fuel allocation Delta E_f, battery allocation Delta E_b, mass m and initial battery
//        energy E_b,init; each omitted parameter takes its nominal value (nominal_lap).
//   qss: full power, unlimited energy (engine/qss), the fast baseline.
//
// The use case computes a typed result (compute_lap, api/lap_result.hpp); the presenter
// (api/lap_presenter.hpp) turns it into the report: the document, and the tables as views of
// it. The request is api/lap_request.hpp, its resolution into solver inputs api/lap_resolve.hpp.
#include <string>

#include "api/lap_presenter.hpp"
#include "api/lap_request.hpp"
#include "api/lap_resolve.hpp"
#include "api/lap_result.hpp"
#include "api/report.hpp"
#include "engine/analysis/lap_analysis.hpp"

namespace pitwall::api {

// Loads, resolves and solves the request, and writes the plot it asks for. Bad input throws
// engine::InputError naming the request's fields. A solve that does not converge is not an
// exception: its SolvedLap says so.
LapResult compute_lap(const LapRequest& request);

// compute_lap, presented (present_lap). A lap that does not converge has "converged": false
// with "status" and "reason" in the document (the CLI exits 1); lap_failure() reads that back.
Report run_lap(const LapRequest& request);
// Empty when the report's laps converged; otherwise "<status>: <reason>" of the first failed.
std::string lap_failure(const Report& report);

// Corner and braking zones and lift and coast: engine/analysis/lap_analysis.hpp (lap_validation
// reads lift_and_coast_m through these names).
using engine::corner_or_braking_mask;
using engine::lift_and_coast_m;

}  // namespace pitwall::api
