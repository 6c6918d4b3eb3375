#pragma once
// The race use cases' typed results (api/race_results.hpp) as Reports: each presenter builds
// the document once, from the result, and lists its tables as views of that document
// (api/table_view.hpp), so a table cell is the document's value at a JSON pointer and the
// JSON, table and CSV outputs cannot disagree. api/race_use_cases.hpp lists the documents.
//
// The write_*_plot functions draw the paper's figure of a result into an SVG file (nothing when
// `file` is empty), adding "plot_file" to the document and a note; an unwritable file is an
// InputError naming the race's plot field.
#include <string>

#include "api/race_results.hpp"
#include "api/report.hpp"

namespace pitwall::api {

Report plan_report(const PlanResult& result);
void write_plan_plot(const PlanResult& result, const std::string& file, Report& report);

Report sweep_report(const SweepResult& result);
void write_sweep_plot(const SweepResult& result, const std::string& file, Report& report);

Report mpc_step_report(const MpcStepResult& result);

Report simulate_report(const SimulateResult& result);
// Only when the two races can be compared (Fig. 14 shows their differences).
void write_simulation_plot(const SimulateResult& result, const std::string& file, Report& report);

}  // namespace pitwall::api
