#pragma once
// RFC 9457 problem documents: every error the service answers is one of these, sent as
// application/problem+json. Validation problems (engine::InputError) become "errors" entries
// with the JSON pointer of the bad field in the request body and the limit it broke.
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/model/error.hpp"

namespace pitwall::server {

// An answer lists this many field problems at most (and their count): a body with thousands of
// bad items must not get an answer thousands of times its size.
inline constexpr std::size_t kListedProblems = 20;

struct Problem {
  int status = 500;
  std::string slug;  // type = https://pitwall.dev/problems/<slug>
  std::string title;
  std::string detail;
  nlohmann::json errors = nullptr;  // [{path, field, message, limit}] or null
  // Set when errors lists only the first kListedProblems of this many.
  std::optional<std::size_t> errors_total;
  std::optional<int> retry_after_s;  // 429 / 503: the Retry-After header

  nlohmann::json to_json() const;
};

// Thrown by handlers; the handler wrapper (http_util.hpp) answers it.
class HttpError : public std::runtime_error {
 public:
  explicit HttpError(Problem p) : std::runtime_error(p.detail), problem_(std::move(p)) {}
  const Problem& problem() const { return problem_; }

 private:
  Problem problem_;
};

Problem make_problem(int status, const std::string& slug, const std::string& title,
                     const std::string& detail);
[[noreturn]] void fail(int status, const std::string& slug, const std::string& title,
                       const std::string& detail);

// "request body: compare/fuel_mj" -> "/compare/fuel_mj" (the readers write the pointer); a bare
// field name ("step_m") -> "/step_m". Empty for fields that are not in the body (a car file's
// line).
std::string json_pointer_of(const std::string& field);

// 400 invalid-field (or 422 infeasible) with one errors[] entry per problem.
Problem problem_from_input_error(const engine::InputError& e, int status = 400,
                                 const std::string& slug = "invalid-field");
// The same from the worker protocol's [{"field", "message", "limit"}]; any other class is a
// 500 whose detail never repeats the worker's message (callers log it).
Problem problem_from_worker_error(const nlohmann::json& error);

}  // namespace pitwall::server
