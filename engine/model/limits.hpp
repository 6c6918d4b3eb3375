#pragma once
// Valid ranges of the engine's inputs, stated once per type: each input struct with limits
// (Car, Regulations, ...) has one table of FieldLimit rows that its problems() applies, that the
// solvers call instead of checking the values again, that the readers of api/ report at the JSON
// member a value came from, and that can be listed (api::input_limits_json, which the tests check
// openapi.yaml against).
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/model/error.hpp"

namespace pitwall::engine {

// One field's allowed interval, in the field's SI unit. An infinite bound is no bound; with
// unlimited_ok, +infinity itself is a valid value ("no limit", null in the regulation files).
struct FieldLimit {
  const char* name;  // the engine field, e.g. "cd0_kg_per_m", "lateral.constant_n"
  const char* unit;  // SI unit, "1" when dimensionless
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_inclusive = true;
  bool max_inclusive = true;
  bool unlimited_ok = false;
  const char* why = "";  // why the limit is there (physics, equation, or plausibility)

  bool contains(double v) const {
    if (unlimited_ok && v == std::numeric_limits<double>::infinity()) return true;
    if (!std::isfinite(v)) return false;
    return (min_inclusive ? v >= min : v > min) && (max_inclusive ? v <= max : v < max);
  }
};

// How a problem names a field. Every value is reported in SI under the engine's name unless a
// FieldNamer says otherwise: a reader passes one that names the member the value was read from
// (its path, its key and the factor from SI to the member's unit). nullopt: do not report this
// field (the reader has reported it already, e.g. as missing).
struct FieldName {
  std::string field;   // where, e.g. "car.json: engine/eta_e_wg_open"
  std::string name;    // the name in the limit text, e.g. "eta_e_wg_open"
  double scale = 1.0;  // value in the member's unit = scale x SI value
};
using FieldNamer = std::function<std::optional<FieldName>(const std::string& engine_field)>;

inline std::optional<FieldName> name_field(const FieldNamer& namer, const std::string& field) {
  if (namer) return namer(field);
  return FieldName{field, field, 1.0};
}

inline std::string format_limit_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

// "0 < c_s <= 1", "eta_e_wg_open < 1"; the bounds times scale.
inline std::string limit_text(const FieldLimit& l, const std::string& name, double scale = 1.0) {
  const bool has_lo = std::isfinite(l.min);
  const bool has_hi = std::isfinite(l.max);
  const std::string lo = format_limit_number(l.min * scale);
  const std::string hi = format_limit_number(l.max * scale);
  std::string out;
  if (has_lo && has_hi) {
    out = lo + (l.min_inclusive ? " <= " : " < ") + name + (l.max_inclusive ? " <= " : " < ") + hi;
  } else if (has_lo) {
    out = name + (l.min_inclusive ? " >= " : " > ") + lo;
  } else if (has_hi) {
    out = name + (l.max_inclusive ? " <= " : " < ") + hi;
  } else {
    out = name + " finite";
  }
  return out;
}

// The problem of `value` against `limit`, or nullopt when it is within it (or the namer skips it).
inline std::optional<FieldProblem> limit_problem(const FieldLimit& limit, double value,
                                                 const FieldNamer& namer,
                                                 const std::string& field) {
  if (limit.contains(value)) return std::nullopt;
  const auto n = name_field(namer, field);
  if (!n) return std::nullopt;
  std::string message = std::isfinite(value) ? "is " + format_limit_number(value * n->scale) +
                                                   ", outside its allowed range"
                                             : "is not a finite number";
  return FieldProblem{n->field, std::move(message), limit_text(limit, n->name, n->scale)};
}

// One row of a type's table: the limit and how to read the field from the struct. `applies`
// (optional) says when the field matters (e.g. the MGU-H values only on a car with an MGU-H).
template <class T>
struct LimitRow {
  FieldLimit limit;
  double (*get)(const T&);
  bool (*applies)(const T&) = nullptr;
};

// Applies every row of `table` to `value`, naming fields `prefix` + the row's name.
template <class T>
void apply_limits(const std::vector<LimitRow<T>>& table, const T& value, const FieldNamer& namer,
                  const std::string& prefix, std::vector<FieldProblem>& out) {
  for (const auto& row : table) {
    if (row.applies != nullptr && !row.applies(value)) continue;
    if (auto p = limit_problem(row.limit, row.get(value), namer, prefix + row.limit.name)) {
      out.push_back(std::move(*p));
    }
  }
}

// Whether the field named `name` of `value` is within its row (relations between fields are
// checked only between valid fields, so that one bad value is one problem).
template <class T>
bool within_limits(const std::vector<LimitRow<T>>& table, const T& value, const std::string& name) {
  for (const auto& row : table) {
    if (name == row.limit.name) return row.limit.contains(row.get(value));
  }
  return false;
}

// The limits of a table, for listing.
template <class T>
std::vector<FieldLimit> limits_of(const std::vector<LimitRow<T>>& table) {
  std::vector<FieldLimit> out;
  for (const auto& row : table) out.push_back(row.limit);
  return out;
}

// The row named `name`; throws std::logic_error when the table has none (a programming error).
template <class T>
const FieldLimit& limit_named(const std::vector<LimitRow<T>>& table, const std::string& name) {
  for (const auto& row : table) {
    if (name == row.limit.name) return row.limit;
  }
  throw std::logic_error("no limit named " + name);
}

}  // namespace pitwall::engine
