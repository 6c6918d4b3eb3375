#pragma once
// Strict JSON reading, shared by every loader of api/ (cars, regulations, tracks, grids,
// requests): each problem of a document (missing or unknown member, wrong type, non-finite or
// out-of-range number) is collected with its "<source>: <json/pointer>" and the limit, so all of
// them are reported together as one engine::InputError. Paths are RFC 6901 JSON pointers
// written without their leading '/' after the source ("car.json: mgu_k/deploy_taper/0/v_kph",
// "~" and "/" in keys escaped as "~0" and "~1"); the service answers them with the '/'.
//
// Values of engine types are read without a range of their own: the reader binds each engine
// field to the member it came from (FieldPaths), and the engine type's problems() - its one
// table of limits (engine/model/limits.hpp) - is reported at that member, in its unit.
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/model/error.hpp"
#include "engine/model/limits.hpp"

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

// "key" as one reference token of a JSON pointer (RFC 6901): "~" -> "~0", "/" -> "~1".
std::string json_pointer_token(const std::string& key);

// The JSON members engine fields were read from, so that an engine type's problems() name the
// member, its key and its unit (engine::FieldNamer). A field whose member could not be read
// (missing, wrong type; reported already) is not reported again.
class FieldPaths {
 public:
  void bind(const std::string& engine_field, engine::FieldName name, bool read);
  // Unbound fields are named "<source>: <engine field>".
  engine::FieldNamer namer(const std::string& source) const;
  // Unbound fields are not reported: a request's struct holds defaults for the members it
  // did not give, and only the given ones are checked.
  engine::FieldNamer bound_namer() const;
  // Where engine field `engine_field` was read from ("<source>: <json/pointer>"), if it was.
  std::optional<std::string> member_of(const std::string& engine_field) const;

 private:
  std::map<std::string, std::optional<engine::FieldName>> names_;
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
  // The value of engine field `engine_field` (limit: its row of the engine type's table), read
  // from member `key` in a unit of `scale` x the SI unit (the caller converts the value returned,
  // in the member's unit, to SI). Only the type and
  // finiteness are checked here; the range is the engine's, reported through `paths`. With
  // limit.unlimited_ok, JSON null is the unlimited value (+infinity) and the member is required.
  double engine_number(const std::string& key, const engine::FieldLimit& limit,
                       const std::string& engine_field, FieldPaths& paths, double scale = 1.0);
  // The same for an optional member: nullopt when absent (or null, with null_is_absent).
  std::optional<double> optional_engine_number(const std::string& key,
                                               const engine::FieldLimit& limit,
                                               const std::string& engine_field, FieldPaths& paths,
                                               double scale = 1.0, bool null_is_absent = false);
  // A whole number (a lap, a count) into an int engine field: a fraction is a problem here,
  // the range the engine's. After a problem: 0, and the field is not reported again.
  std::optional<int> optional_engine_whole(const std::string& key, const engine::FieldLimit& limit,
                                           const std::string& engine_field, FieldPaths& paths,
                                           bool null_is_absent = false);
  int engine_whole(const std::string& key, const engine::FieldLimit& limit,
                   const std::string& engine_field, FieldPaths& paths);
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

  // "<source>: <path>/<key>"; `key` is a member's name or a pointer below this object
  // ("points/3"): the caller escapes names that hold "~" or "/" (json_pointer_token). A source
  // that is itself a member of a document ("request body: items/2/request") is continued:
  // "request body: items/2/request/laps", one pointer into the one document.
  std::string field(const std::string& key) const;
  // The reader of element `index` of array member `key` (which the caller has checked).
  JsonFields element(const std::string& key, std::size_t index);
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
