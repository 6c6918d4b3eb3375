#include "cli/args.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "engine/model/error.hpp"

namespace pitwall::cli {
namespace {

// The flags every command takes: how its report is printed (cli/output.hpp).
const FlagSpec kCommonFlags[] = {
    {"format", "table|json|csv", "output format; errors too are JSON with json (on stdout)",
     "table"},
    {"table", "NAME",
     "only this table of the report (csv writes one table: by default the main one)", ""},
    {"wide", "", "every column of a table, however wide (default: within 120 characters)", ""},
};

const FlagSpec* find_flag(const CommandSpec& spec, const std::string& name) {
  for (const auto& f : kCommonFlags) {
    if (f.name == name) return &f;
  }
  for (const auto& f : spec.flags) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

}  // namespace

std::size_t edit_distance(const std::string& a, const std::string& b) {
  // Optimal string alignment: insertions, deletions, substitutions and adjacent swaps.
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[a.size()][b.size()];
}

std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  // Close enough to be a typo: a third of the word's letters, at least one, at most three.
  const std::size_t allowed = std::clamp<std::size_t>(word.size() / 3, 1, 3);
  std::string best;
  std::size_t best_distance = allowed + 1;
  for (const auto& c : candidates) {
    const std::size_t dist = edit_distance(word, c);
    if (dist < best_distance) {
      best = c;
      best_distance = dist;
    }
  }
  return best;
}

Args Args::parse(const CommandSpec& spec, const std::vector<std::string>& argv) {
  Args args;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a == "--help" || a == "-h") {
      args.help_ = true;
      continue;
    }
    if (a.rfind("--", 0) != 0) {
      if (args.positionals_.size() >= spec.max_positionals) {
        throw engine::InputError("argument '" + a + "'",
                                 "unexpected argument for 'pitwall " + spec.path + "'",
                                 std::to_string(spec.max_positionals) + " positional argument(s)");
      }
      args.positionals_.push_back(a);
      continue;
    }
    std::string name = a.substr(2);
    std::optional<std::string> inline_value;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const FlagSpec* flag = find_flag(spec, name);
    if (flag == nullptr) {
      std::vector<std::string> names;
      for (const auto& f : kCommonFlags) names.push_back(f.name);
      for (const auto& f : spec.flags) names.push_back(f.name);
      const std::string guess = nearest(name, names);
      throw engine::InputError(
          "--" + name,
          "unknown flag for 'pitwall " + spec.path + "'" +
              (guess.empty() ? std::string() : ": did you mean '--" + guess + "'?"),
          "see 'pitwall " + spec.path + " --help'");
    }
    if (flag->placeholder.empty()) {
      if (inline_value) throw engine::InputError("--" + name, "is a switch and takes no value");
      args.values_[name] = "true";
      continue;
    }
    if (inline_value) {
      args.values_[name] = *inline_value;
    } else if (i + 1 < argv.size()) {
      args.values_[name] = argv[++i];
    } else {
      throw engine::InputError("--" + name, "needs a value", flag->placeholder);
    }
    args.all_values_[name].push_back(args.values_[name]);
  }
  if (const auto f = args.get("format"); f && *f != "table" && *f != "json" && *f != "csv") {
    throw engine::InputError("--format", "unknown format '" + *f + "'", "table, json or csv");
  }
  return args;
}

std::optional<std::string> Args::get(const std::string& flag) const {
  const auto it = values_.find(flag);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> Args::all(const std::string& flag) const {
  const auto it = all_values_.find(flag);
  return it == all_values_.end() ? std::vector<std::string>{} : it->second;
}

std::string Args::get_or(const std::string& flag, const std::string& fallback) const {
  return get(flag).value_or(fallback);
}

std::optional<double> Args::number(const std::string& flag) const {
  const auto text = get(flag);
  if (!text) return std::nullopt;
  char* end = nullptr;
  const double value = std::strtod(text->c_str(), &end);
  if (text->empty() || end != text->c_str() + text->size() || !std::isfinite(value)) {
    throw engine::InputError("--" + flag, "'" + *text + "' is not a finite number");
  }
  return value;
}

double Args::number_or(const std::string& flag, double fallback) const {
  return number(flag).value_or(fallback);
}

std::optional<int> Args::whole(const std::string& flag, const engine::FieldLimit& limit) const {
  const auto value = number(flag);
  if (!value) return std::nullopt;
  const std::string name = "--" + flag;
  if (std::floor(*value) != *value || std::abs(*value) > std::numeric_limits<int>::max())
    throw engine::InputError(name, "must be a whole number", engine::limit_text(limit, limit.name));
  const engine::FieldNamer namer = [&](const std::string&) {
    return std::optional<engine::FieldName>(engine::FieldName{name, limit.name, 1.0});
  };
  if (auto problem = engine::limit_problem(limit, *value, namer, limit.name))
    throw engine::InputError(std::vector<engine::FieldProblem>{std::move(*problem)});
  return static_cast<int>(*value);
}

std::string help_text(const CommandSpec& spec) {
  std::ostringstream out;
  out << spec.summary << "\n\nUsage: " << spec.usage << "\n\nFlags:\n";
  std::vector<FlagSpec> flags = spec.flags;
  for (const auto& f : kCommonFlags) flags.push_back(f);
  flags.push_back({"help", "", "show this help", ""});
  for (const auto& f : flags) {
    std::string left = "  --" + f.name + (f.placeholder.empty() ? "" : " " + f.placeholder);
    if (left.size() < 28) left.resize(28, ' ');
    out << left << " " << f.help;
    if (!f.default_value.empty()) out << " (default: " << f.default_value << ")";
    out << "\n";
  }
  return out.str();
}

}  // namespace pitwall::cli
