#pragma once
// Strict JSON reading, shared by every loader of api/ (cars, regulations, tracks, grids,
// requests): each problem of a document (missing or unknown member, wrong type, non-finite or
// out-of-range number) is collected with its "<source>: <json/path>" and the limit, so all of
// them are reported together as one engine::InputError.
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/model/error.hpp"

namespace pitwall::api {

// Reads a JSON file. Unreadable file: InputError naming `field`; invalid JSON or a duplicate
// key: InputError naming "<path>:<line>:<column>" or the key.
nlohmann::json read_json_file(const std::filesystem::path& path, const std::string& field);

// ---- Strict field access, shared by the loaders of api/ (cars, regulations, requests).

// An allowed interval; the bounds may be open or closed, infinite for none.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  bool contains(double x) const {
    return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  std::string text(const std::string& name) const;  // e.g. "0 < c_s <= 1"

  static Range positive(double hi = std::numeric_limits<double>::infinity()) {
    return {0.0, hi, true, false};
  }
  static Range non_negative(double hi = std::numeric_limits<double>::infinity()) {
    return {0.0, hi, false, false};
  }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
};

// Reads the members of one JSON object, recording every problem (missing member, wrong type,
// non-finite or out-of-range number) in `problems` instead of throwing, so that a document's
// problems are reported together. A failed read returns NaN / false / "" and the caller goes
// on. Call finish() after the last read to report members nobody asked for.
class JsonFields {
 public:
  JsonFields(const nlohmann::json* object, std::string source, std::string path,
             std::vector<engine::FieldProblem>& problems);

  bool valid() const { return object_ != nullptr; }
  double number(const std::string& key, const Range& range);
  // JSON null means "unlimited": returns +infinity.
  double number_or_null(const std::string& key, const Range& range);
  std::optional<double> optional_number(const std::string& key, const Range& range);
  bool boolean(const std::string& key);
  std::optional<bool> optional_boolean(const std::string& key);
  std::string text(const std::string& key);
  std::optional<std::string> optional_text(const std::string& key);
  // A nested object; an invalid reader (reads nothing, reports nothing more) if it is
  // missing or not an object.
  JsonFields object(const std::string& key);
  // The raw member, or nullptr when absent (then nothing is reported); marks it as known.
  const nlohmann::json* member(const std::string& key);
  void finish();

  std::string field(const std::string& key) const;  // "<source>: <path>/<key>"
  void problem(const std::string& key, const std::string& message, const std::string& limit);
  std::vector<engine::FieldProblem>& problems() { return *problems_; }

 private:
  double checked(const std::string& key, const nlohmann::json& value, const Range& range);

  const nlohmann::json* object_;
  std::string source_;
  std::string path_;
  std::vector<engine::FieldProblem>* problems_;
  std::set<std::string> known_;
};

}  // namespace pitwall::api
