#pragma once
// Errors for bad input, shared by every layer. Each problem names where it is (a file, a line,
// a JSON path or a flag), what is wrong, and the limit it broke, so that the CLI can print it
// and the service can turn it into an RFC 9457 problem document without re-parsing text.
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace pitwall::engine {

struct FieldProblem {
  std::string field;    // e.g. "cars/f1-2021.json: cd0_kg_per_m", "Sakhir.csv:17", "--step-m"
  std::string message;  // what is wrong, e.g. "must be positive"
  std::string limit;    // the limit broken, e.g. "> 0", or empty when none applies
};

class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<FieldProblem> problems)
      : std::runtime_error(format(problems)), problems_(std::move(problems)) {}
  InputError(std::string field, std::string message, std::string limit = {})
      : InputError(
            std::vector<FieldProblem>{{std::move(field), std::move(message), std::move(limit)}}) {}

  const std::vector<FieldProblem>& problems() const { return problems_; }

 private:
  static std::string format(const std::vector<FieldProblem>& problems) {
    std::string out;
    for (const auto& p : problems) {
      if (!out.empty()) out += "\n";
      out += p.field + ": " + p.message;
      if (!p.limit.empty()) out += " (limit: " + p.limit + ")";
    }
    return out;
  }
  std::vector<FieldProblem> problems_;
};

}  // namespace pitwall::engine
