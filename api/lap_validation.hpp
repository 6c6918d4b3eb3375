#pragma once
// `pitwall validate lap`: the lap solver against the paper (Duhr et al. 2023, §IV-V) and
// against itself, written to docs/validation.md with SVG figures. Sections: the calibrated
// nominal laps (Bahrain, Spa) and the binding fuel allocation; sensitivities from the
// multipliers against finite differences of two solves, incl. the mass sensitivity vs the
// paper's 0.0351 / 0.0528 s/kg; Fig. 5 (two scenarios), Fig. 6 (battery path bounds), Fig. 8
// (the two branches of lap time vs Delta E_f); convergence in the step (5 m vs 2.5 m) and the
// consistency of the NLP with the QSS lap; and a link to the racing lines' own page
// (docs/validation-lines.md, written by `pitwall validate lines`, api/lines_validation.hpp), so
// that regenerating either page keeps the other.
//
// The scenarios and checks are data (api/lap_validation_spec.hpp), the page one template
// (api/lap_validation_doc.hpp). A quick run (LapValidationRequest::quick) solves the scenarios
// marked quick (Fig. 8 on the four points that bracket the kink, no envelope study: 23 solves,
// about 10 s of CPU) and runs every check on them: the form that runs in CI.
//
// All solves run one after another in this process (Ipopt 3.11.9 + MUMPS is not thread-safe).
#include <functional>
#include <optional>
#include <string>

#include "api/report.hpp"

namespace pitwall::api {

struct LapValidationRequest {
  std::string car = "f1-2021";
  std::string regulations = "f1-2014-2021";
  std::string out_file = "docs/validation.md";  // empty: do not write the document
  std::string img_dir = "docs/img";             // SVG figures; linked relative to out_file
  double step_m = 5.0;
  double fine_step_m = 2.5;            // the convergence check's second step
  std::optional<double> time_limit_s;  // per solve; default: the solver's (30 s)
  bool quick = false;                  // only the scenarios marked quick (Scenario::quick)
  std::function<void(const std::string&)> progress;  // one line per solve (may be empty)
};

// Runs every scenario (the quick ones with quick) and every check whose scenarios ran. Report:
// document {quick, definitions_hash, cases [...], checks [{id, section, check, value,
// expected, reference, tolerance, pass, informational, why}], files [...]}, tables "checks"
// (section, check, value, expected, result) and "solves"; throws engine::InputError for bad
// input (unknown car, unwritable output).
Report validate_lap(const LapValidationRequest& request);

// True when every check of a validate_lap report passed.
bool validation_passed(const Report& report);

}  // namespace pitwall::api
