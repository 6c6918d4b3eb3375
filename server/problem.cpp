#include "server/problem.hpp"

#include <cctype>

namespace pitwall::server {
namespace {

using nlohmann::json;

// A field named by itself, e.g. a query parameter ("samples"): its own pointer.
bool is_plain_name(const std::string& f) {
  if (f.empty() || !(std::islower(static_cast<unsigned char>(f[0])) || f[0] == '_')) return false;
  for (const char c : f) {
    if (!(std::islower(static_cast<unsigned char>(c)) ||
          std::isdigit(static_cast<unsigned char>(c)) || c == '_' || c == '/')) {
      return false;
    }
  }
  return true;
}

json error_entry(const std::string& field, const std::string& message, const std::string& limit) {
  return {{"path", json_pointer_of(field)},
          {"field", field},
          {"message", message},
          {"limit", limit.empty() ? json() : json(limit)}};
}

}  // namespace

json Problem::to_json() const {
  json doc{{"type", "https://pitwall.dev/problems/" + slug},
           {"title", title},
           {"status", status},
           {"detail", detail}};
  if (!errors.is_null()) doc["errors"] = errors;
  if (errors_total) doc["errors_total"] = *errors_total;
  return doc;
}

Problem make_problem(int status, const std::string& slug, const std::string& title,
                     const std::string& detail) {
  Problem p;
  p.status = status;
  p.slug = slug;
  p.title = title;
  p.detail = detail;
  return p;
}

void fail(int status, const std::string& slug, const std::string& title,
          const std::string& detail) {
  throw HttpError(make_problem(status, slug, title, detail));
}

std::string json_pointer_of(const std::string& field) {
  // The readers name a body's members "request body: <json pointer>" (api/json_fields.hpp).
  const std::string body = "request body";
  if (field.rfind(body, 0) == 0) {
    std::string f = field.substr(body.size());
    if (f.rfind(": ", 0) == 0) f = f.substr(2);
    return "/" + f;
  }
  return is_plain_name(field) ? "/" + field : "";
}

Problem problem_from_input_error(const engine::InputError& e, int status, const std::string& slug) {
  Problem p = make_problem(
      status, slug,
      status == 422 ? "The request is physically impossible" : "The request has invalid fields",
      e.problems().size() == 1 ? e.problems().front().field + ": " + e.problems().front().message
                               : std::to_string(e.problems().size()) + " problems, see errors");
  p.errors = json::array();
  for (const auto& fp : e.problems()) {
    if (p.errors.size() == kListedProblems) {
      p.errors_total = e.problems().size();
      break;
    }
    p.errors.push_back(error_entry(fp.field, fp.message, fp.limit));
  }
  return p;
}

Problem problem_from_worker_error(const json& error) {
  const auto cls = error.value("class", std::string("internal"));
  if (cls == "invalid" || cls == "infeasible") {
    std::vector<engine::FieldProblem> problems;
    for (const auto& item : error.value("problems", json::array())) {
      problems.push_back({item.value("field", std::string()), item.value("message", std::string()),
                          item.value("limit", std::string())});
    }
    if (problems.empty()) problems.push_back({"", error.value("message", std::string()), ""});
    const bool infeasible = cls == "infeasible";
    return problem_from_input_error(engine::InputError(problems), infeasible ? 422 : 400,
                                    infeasible ? "infeasible" : "invalid-field");
  }
  // The worker's message is an exception's text (it may name files of the server): the
  // caller logs it with the request id, the answer does not carry it.
  return make_problem(500, "internal-error", "The computation failed unexpectedly",
                      "an unexpected error was logged with the request id");
}

}  // namespace pitwall::server
