#pragma once
// docs/validation.md from the results of `pitwall validate lap`: one template (the page's prose,
// with {{placeholders}}) and the values that fill it: the tables, the figures (SVG, written to
// the image folder) and the numbers, each from the solved cases or from a check
// ({{check.<id>.value}}, .expected, .reference, .result). The page records definitions_hash(),
// so a page written from other scenarios, checks or template is recognisably stale.
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api/lap_validation_spec.hpp"

namespace pitwall::api::lap_validation {

std::string_view page_template();

// SHA-256 of the scenarios, the checks (definitions_json) and page_template().
std::string definitions_hash();
// The hash a page records; empty when it records none.
std::string recorded_hash(std::string_view page);

// Replaces each {{key}} of `text` by values[key]; throws std::logic_error naming a key it lacks.
std::string render(std::string_view text, const std::map<std::string, std::string>& values);

struct PageInput {
  const Results* results = nullptr;
  const std::vector<Outcome>* outcomes = nullptr;
  std::string car, regulations;   // names
  std::string out_file, img_dir;  // the page and its figures (none written when empty)
  bool quick = false;
  std::optional<double> time_limit_s;            // per solve, when not the solver's default
  std::vector<std::vector<std::string>> solves;  // rows of the solves table
  std::vector<std::string> failures;             // solves that did not converge, with the reason
};

struct Page {
  std::string text;
  std::vector<std::string> files;  // the figures written
};

Page render_page(const PageInput& in);

}  // namespace pitwall::api::lap_validation
