#pragma once
// Helpers for the loader tests: the shipped documents, and the problems a loader reports.
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/model/error.hpp"

namespace pitwall::test {

inline nlohmann::json shipped(const std::string& relative) {
  std::ifstream in(std::string(PITWALL_SOURCE_DIR) + "/data/" + relative);
  EXPECT_TRUE(in.good()) << relative;
  return nlohmann::json::parse(in);
}

// The problems `load` reports (empty when it accepts the document).
inline std::vector<engine::FieldProblem> problems_of(const std::function<void()>& load) {
  try {
    load();
  } catch (const engine::InputError& e) {
    return e.problems();
  }
  return {};
}

// The problem reported for `field`, or a failed expectation listing what was reported.
inline engine::FieldProblem problem_for(const std::vector<engine::FieldProblem>& problems,
                                        const std::string& field) {
  for (const auto& p : problems) {
    if (p.field == field) return p;
  }
  std::string got;
  for (const auto& p : problems) got += "\n  " + p.field + ": " + p.message + " [" + p.limit + "]";
  ADD_FAILURE() << "no problem reported for '" << field << "'; got:" << got;
  return {};
}

}  // namespace pitwall::test
