#pragma once
// A small declarative flag parser for the pitwall subcommands: each command declares its flags
// (name, value placeholder, help, default), so --help is generated, unknown flags are rejected
// and every bad value is reported as an InputError naming the flag and its limit.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/model/limits.hpp"

namespace pitwall::cli {

struct FlagSpec {
  std::string name;         // without the leading "--", e.g. "step-m"
  std::string placeholder;  // e.g. "M"; empty for a boolean switch
  std::string help;
  std::string default_value;  // shown in --help; empty when there is none
};

struct CommandSpec {
  std::string path;     // e.g. "lap" or "track import"
  std::string summary;  // one line
  std::string usage;    // e.g. "pitwall track import FILE [flags]"
  std::vector<FlagSpec> flags;
  std::size_t max_positionals = 0;
};

class Args {
 public:
  // Parses argv after the command path. Throws engine::InputError on unknown flags (naming the
  // nearest known one), missing values or too many positional arguments. "--format", "--table"
  // and "--wide" are accepted by every command (cli/output.hpp).
  static Args parse(const CommandSpec& spec, const std::vector<std::string>& argv);

  bool help() const { return help_; }
  bool has(const std::string& flag) const { return values_.count(flag) != 0; }
  std::optional<std::string> get(const std::string& flag) const;  // the last if repeated
  // Every value of a flag given more than once (e.g. --telemetry A --telemetry B), in order.
  std::vector<std::string> all(const std::string& flag) const;
  std::string get_or(const std::string& flag, const std::string& fallback) const;
  // Numeric flags: the value must parse completely and be finite, else InputError.
  std::optional<double> number(const std::string& flag) const;
  double number_or(const std::string& flag, double fallback) const;
  // A whole-number flag within `limit`, a row of the table that states the value's range for
  // every front end (the engine's or api's), so the CLI refuses what a request body would, in
  // the same words: else InputError naming the flag and the row's limit.
  std::optional<int> whole(const std::string& flag, const engine::FieldLimit& limit) const;
  const std::vector<std::string>& positionals() const { return positionals_; }

 private:
  bool help_ = false;
  std::map<std::string, std::string> values_;
  std::map<std::string, std::vector<std::string>> all_values_;
  std::vector<std::string> positionals_;
};

std::string help_text(const CommandSpec& spec);

// The edit distance of two words (insertions, deletions, substitutions, adjacent swaps).
std::size_t edit_distance(const std::string& a, const std::string& b);
// The candidate a mistyped word most likely meant ("did you mean"), or empty when none is close.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace pitwall::cli
