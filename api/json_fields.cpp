#include "api/json_fields.hpp"

#include <fstream>
#include <sstream>

#include <fmt/format.h>

namespace pitwall::api {
namespace {

using engine::FieldProblem;
using engine::InputError;
using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

std::string json_pointer_token(const std::string& key) {
  std::string out;
  for (const char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

void FieldPaths::bind(const std::string& engine_field, engine::FieldName name, bool read) {
  if (read) {
    names_[engine_field] = std::move(name);
  } else {
    names_[engine_field] = std::nullopt;
  }
}

engine::FieldNamer FieldPaths::namer(const std::string& source) const {
  return [names = names_, source](const std::string& field) -> std::optional<engine::FieldName> {
    const auto it = names.find(field);
    if (it == names.end()) return engine::FieldName{source + ": " + field, field, 1.0};
    return it->second;
  };
}

engine::FieldNamer FieldPaths::bound_namer() const {
  return [names = names_](const std::string& field) -> std::optional<engine::FieldName> {
    const auto it = names.find(field);
    if (it == names.end()) return std::nullopt;
    return it->second;
  };
}

std::optional<std::string> FieldPaths::member_of(const std::string& engine_field) const {
  const auto it = names_.find(engine_field);
  if (it == names_.end() || !it->second) return std::nullopt;
  return it->second->field;
}

// ---- Range and JsonFields.

std::string Range::text(const std::string& name) const {
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return fmt::format("{:.6g}", lo) + (lo_open ? " < " : " <= ") + name +
           (hi_open ? " < " : " <= ") + fmt::format("{:.6g}", hi);
  }
  if (has_lo) return name + (lo_open ? " > " : " >= ") + fmt::format("{:.6g}", lo);
  if (has_hi) return name + (hi_open ? " < " : " <= ") + fmt::format("{:.6g}", hi);
  return name + " finite";
}

JsonFields::JsonFields(const json* object, std::string source, std::string path,
                       std::vector<FieldProblem>& problems)
    : object_(object != nullptr && object->is_object() ? object : nullptr),
      source_(std::move(source)),
      path_(std::move(path)),
      problems_(&problems) {}

std::string JsonFields::field(const std::string& key) const {
  const std::string p = path_.empty() ? key : (key.empty() ? path_ : path_ + "/" + key);
  if (p.empty()) return source_;
  // A source "<document>: <pointer>" is a member of that document: its pointer goes on.
  return source_.find(": ") != std::string::npos ? source_ + "/" + p : source_ + ": " + p;
}

JsonFields JsonFields::element(const std::string& key, std::size_t index) {
  const json* array = member(key);
  const json* item =
      array != nullptr && array->is_array() && index < array->size() ? &(*array)[index] : nullptr;
  const std::string k = json_pointer_token(key);
  return JsonFields(item, source_,
                    (path_.empty() ? k : path_ + "/" + k) + "/" + std::to_string(index),
                    *problems_);
}

void JsonFields::problem(const std::string& key, const std::string& message,
                         const std::string& limit) {
  problems_->push_back({field(key), message, limit});
}

const json* JsonFields::member(const std::string& key) {
  if (object_ == nullptr) return nullptr;
  known_.insert(key);
  const auto it = object_->find(key);
  return it == object_->end() ? nullptr : &*it;
}

double JsonFields::checked(const std::string& key, const json& value, const Range& range) {
  if (!value.is_number()) {
    problem(key, "must be a number, not " + std::string(value.type_name()), range.text(key));
    return kNaN;
  }
  const double x = value.get<double>();
  if (!std::isfinite(x)) {
    problem(key, "is not a finite number", range.text(key));
    return kNaN;
  }
  if (!range.contains(x)) {
    problem(key, "is " + fmt::format("{:.6g}", x) + ", outside its allowed range", range.text(key));
    return kNaN;
  }
  return x;
}

double JsonFields::number(const std::string& key, const Range& range) {
  if (object_ == nullptr) return kNaN;
  const json* v = member(key);
  if (v == nullptr) {
    problem(key, "is missing", range.text(key));
    return kNaN;
  }
  return checked(key, *v, range);
}

double JsonFields::number_or_null(const std::string& key, const Range& range) {
  if (object_ == nullptr) return kNaN;
  const json* v = member(key);
  if (v == nullptr) {
    problem(key, "is missing (null means unlimited)", range.text(key) + " or null");
    return kNaN;
  }
  if (v->is_null()) return kInf;
  return checked(key, *v, range);
}

std::optional<double> JsonFields::optional_number(const std::string& key, const Range& range) {
  const json* v = member(key);
  if (v == nullptr) return std::nullopt;
  return checked(key, *v, range);
}

bool JsonFields::boolean(const std::string& key) {
  if (object_ == nullptr) return false;
  const json* v = member(key);
  if (v == nullptr) {
    problem(key, "is missing", "true or false");
    return false;
  }
  if (!v->is_boolean()) {
    problem(key, "must be true or false, not " + std::string(v->type_name()), "true or false");
    return false;
  }
  return v->get<bool>();
}

std::optional<bool> JsonFields::optional_boolean(const std::string& key) {
  const json* v = member(key);
  if (v == nullptr) return std::nullopt;
  if (!v->is_boolean()) {
    problem(key, "must be true or false, not " + std::string(v->type_name()), "true or false");
    return false;
  }
  return v->get<bool>();
}

std::string JsonFields::text(const std::string& key) {
  if (object_ == nullptr) return {};
  const json* v = member(key);
  if (v == nullptr) {
    problem(key, "is missing", "a non-empty string");
    return {};
  }
  if (!v->is_string() || v->get<std::string>().empty()) {
    problem(key, "must be a non-empty string", "a non-empty string");
    return {};
  }
  return v->get<std::string>();
}

std::optional<std::string> JsonFields::optional_text(const std::string& key) {
  const json* v = member(key);
  if (v == nullptr) return std::nullopt;
  if (!v->is_string()) {
    problem(key, "must be a string, not " + std::string(v->type_name()), "a string");
    return std::string{};
  }
  return v->get<std::string>();
}

double JsonFields::engine_number(const std::string& key, const engine::FieldLimit& limit,
                                 const std::string& engine_field, FieldPaths& paths, double scale) {
  std::string text = engine::limit_text(limit, key, scale);
  double x = kNaN;
  if (object_ != nullptr) {
    const json* v = member(key);
    if (v == nullptr) {
      problem(key, limit.unlimited_ok ? "is missing (null means unlimited)" : "is missing",
              limit.unlimited_ok ? text + " or null" : text);
    } else if (v->is_null() && limit.unlimited_ok) {
      x = kInf;
    } else if (!v->is_number()) {
      problem(key, "must be a number, not " + std::string(v->type_name()), text);
    } else if (!std::isfinite(v->get<double>())) {
      problem(key, "is not a finite number", text);
    } else {
      x = v->get<double>();
    }
  }
  paths.bind(engine_field, {field(key), key, scale}, !std::isnan(x));
  return x;
}

std::optional<double> JsonFields::optional_engine_number(const std::string& key,
                                                         const engine::FieldLimit& limit,
                                                         const std::string& engine_field,
                                                         FieldPaths& paths, double scale,
                                                         bool null_is_absent) {
  const json* v = member(key);
  if (v == nullptr || (null_is_absent && v->is_null())) return std::nullopt;
  return engine_number(key, limit, engine_field, paths, scale);
}

std::optional<int> JsonFields::optional_engine_whole(const std::string& key,
                                                     const engine::FieldLimit& limit,
                                                     const std::string& engine_field,
                                                     FieldPaths& paths, bool null_is_absent) {
  const auto x = optional_engine_number(key, limit, engine_field, paths, 1.0, null_is_absent);
  if (!x) return std::nullopt;
  if (std::isnan(*x)) return 0;
  // Beyond an int the value is no lap or count either: the engine's limit says so here,
  // where the value still exists.
  constexpr double kIntMax = 2147483647.0;
  if (std::abs(*x) > kIntMax) {
    if (auto p = engine::limit_problem(limit, *x, paths.bound_namer(), engine_field))
      problems_->push_back(std::move(*p));
    paths.bind(engine_field, {}, false);
    return 0;
  }
  if (std::floor(*x) != *x) {
    problem(key, "must be a whole number", engine::limit_text(limit, key));
    paths.bind(engine_field, {}, false);
    return 0;
  }
  return static_cast<int>(*x);
}

int JsonFields::engine_whole(const std::string& key, const engine::FieldLimit& limit,
                             const std::string& engine_field, FieldPaths& paths) {
  if (object_ != nullptr && member(key) == nullptr) {
    problem(key, "is missing", engine::limit_text(limit, key));
    paths.bind(engine_field, {}, false);
    return 0;
  }
  return optional_engine_whole(key, limit, engine_field, paths).value_or(0);
}

JsonFields JsonFields::object(const std::string& key) {
  const std::string path =
      path_.empty() ? json_pointer_token(key) : path_ + "/" + json_pointer_token(key);
  if (object_ == nullptr) return JsonFields(nullptr, source_, path, *problems_);
  const json* v = member(key);
  if (v == nullptr) {
    problem(key, "is missing", "a JSON object");
  } else if (!v->is_object()) {
    problem(key, "must be a JSON object, not " + std::string(v->type_name()), "a JSON object");
  }
  return JsonFields(v, source_, path, *problems_);
}

void JsonFields::finish() {
  if (object_ == nullptr) return;
  for (const auto& [key, value] : object_->items()) {
    if (known_.count(key) == 0) {
      std::string allowed;
      for (const auto& k : known_) allowed += (allowed.empty() ? "" : ", ") + k;
      problem(json_pointer_token(key), "is not a known field", "one of: " + allowed);
    }
  }
}

// ---- Files.

json read_json_file(const std::filesystem::path& path, const std::string& field) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(field, "cannot read file '" + path.string() + "'");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  // Duplicate keys would silently keep the last value; report them instead.
  std::vector<std::set<std::string>> open_objects;
  std::vector<FieldProblem> duplicates;
  auto callback = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) {
      open_objects.emplace_back();
    } else if (event == json::parse_event_t::object_end && !open_objects.empty()) {
      open_objects.pop_back();
    } else if (event == json::parse_event_t::key && !open_objects.empty()) {
      const auto key = parsed.get<std::string>();
      if (!open_objects.back().insert(key).second) {
        duplicates.push_back(
            {path.string() + ": " + key, "is given twice in one object", "each key once"});
      }
    }
    return true;
  };
  try {
    json doc = json::parse(text, callback);
    if (!duplicates.empty()) throw InputError(std::move(duplicates));
    return doc;
  } catch (const json::parse_error& e) {
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = e.what();
    if (const auto c = what.find(": ", what.find("column")); c != std::string::npos) {
      what = what.substr(c + 2);
    }
    throw InputError(path.string() + ":" + std::to_string(line) + ":" + std::to_string(column),
                     "invalid JSON: " + what);
  } catch (const json::out_of_range& e) {
    // nlohmann reports a number too large for a double (e.g. 1e999) this way, without a
    // position.
    std::string what = e.what();
    if (const auto c = what.find("] "); c != std::string::npos) what = what.substr(c + 2);
    throw InputError(path.string(), "invalid JSON: " + what, "finite numbers");
  }
}

}  // namespace pitwall::api
