// pitwall: the command-line front end. It parses flags, calls the same use-case functions the
// server calls, and prints their reports as a table, JSON or CSV; errors as text on stderr or,
// with --format json, as one JSON object on stdout.
#include <algorithm>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/version.hpp"
#include "cli/command.hpp"
#include "engine/model/error.hpp"

namespace pitwall::cli {
std::vector<Command> serve_commands();  // cmd_serve.cpp
}  // namespace pitwall::cli

namespace {

using pitwall::cli::Command;
using pitwall::engine::FieldProblem;

std::vector<Command> all_commands() {
  std::vector<Command> all;
  for (auto* group :
       {&pitwall::cli::track_commands, &pitwall::cli::lap_commands, &pitwall::cli::map_commands,
        &pitwall::cli::worker_commands, &pitwall::cli::validate_commands,
        &pitwall::cli::race_commands, &pitwall::cli::car_commands, &pitwall::cli::serve_commands}) {
    for (auto& c : (*group)()) all.push_back(std::move(c));
  }
  return all;
}

std::vector<std::string> path_words(const std::string& path) {
  std::vector<std::string> words;
  for (std::size_t b = 0, e; b < path.size(); b = e + 1) {
    e = path.find(' ', b);
    if (e == std::string::npos) e = path.size();
    words.push_back(path.substr(b, e - b));
  }
  return words;
}

void print_commands(const std::vector<const Command*>& commands, std::ostream& out) {
  for (const auto* c : commands) {
    std::string left = "  " + c->spec.path;
    if (left.size() < 20) left.resize(20, ' ');
    out << left << " " << c->spec.summary << "\n";
  }
}

void print_overview(const std::vector<Command>& commands, std::ostream& out) {
  out << "pitwall - minimum-race-time energy allocation for hybrid race cars\n\n"
         "Usage: pitwall COMMAND [flags]   (pitwall COMMAND --help for its flags)\n"
         "       pitwall --version\n\nCommands:\n";
  std::vector<const Command*> all;
  for (const auto& c : commands) all.push_back(&c);
  print_commands(all, out);
}

// The commands of a group ("map": map build, map fit, ...): their path starts with `group`.
std::vector<const Command*> group_of(const std::vector<Command>& commands,
                                     const std::string& group) {
  std::vector<const Command*> out;
  for (const auto& c : commands) {
    const auto words = path_words(c.spec.path);
    if (words.size() > 1 && words[0] == group) out.push_back(&c);
  }
  return out;
}

// "--format json" (or --format=json) anywhere on the line: errors are then JSON too, even those
// found before the flags are parsed (an unknown command or flag).
bool wants_json(const std::vector<std::string>& words) {
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (words[i] == "--format=json") return true;
    if (words[i] == "--format" && i + 1 < words.size() && words[i + 1] == "json") return true;
  }
  return false;
}

// An error, the way the command line asked for output: text on stderr, or with --format json
// one JSON object on stdout (so that stdout is always one document):
//   {"error": {"command", "exit_code", "message", "problems": [{"field", "message", "limit"}]}}
int fail(bool json, const std::string& command, int code, const std::string& message,
         const std::vector<FieldProblem>& problems) {
  if (json) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& p : problems)
      list.push_back({{"field", p.field}, {"message", p.message}, {"limit", p.limit}});
    std::cout << nlohmann::json{{"error",
                                 {{"command", command},
                                  {"exit_code", code},
                                  {"message", message},
                                  {"problems", list}}}}
                     .dump(2)
              << "\n";
    return code;
  }
  std::cerr << "pitwall" << (command.empty() ? "" : " " + command) << ": " << message << "\n";
  for (const auto& p : problems) {
    std::cerr << p.field << ": " << p.message;
    if (!p.limit.empty()) std::cerr << " (limit: " << p.limit << ")";
    std::cerr << "\n";
  }
  return code;
}

std::string names_of(const std::vector<const Command*>& commands, std::size_t skip_words) {
  std::string out;
  for (const auto* c : commands) {
    const auto words = path_words(c->spec.path);
    std::string name;
    for (std::size_t i = skip_words; i < words.size(); ++i)
      name += (name.empty() ? "" : " ") + words[i];
    out += (out.empty() ? "" : ", ") + name;
  }
  return out;
}

// No command matched: a group without (or with a mistyped) subcommand, or a mistyped command.
int no_command(const std::vector<Command>& commands, const std::vector<std::string>& words,
               bool json) {
  const auto group = group_of(commands, words[0]);
  if (!group.empty()) {
    const bool help =
        words.size() > 1 && (words[1] == "--help" || words[1] == "-h" || words[1] == "help");
    if (help) {
      std::cout << "pitwall " << words[0] << ": subcommands\n\n";
      print_commands(group, std::cout);
      return 0;
    }
    std::vector<FieldProblem> problems;
    std::string message;
    if (words.size() == 1 || words[1].rfind("-", 0) == 0) {
      message = "a subcommand is required";
      problems.push_back({"SUBCOMMAND", "is required", "one of: " + names_of(group, 1)});
    } else {
      std::vector<std::string> names;
      for (const auto* c : group) names.push_back(path_words(c->spec.path)[1]);
      const std::string guess = pitwall::cli::nearest(words[1], names);
      message = "unknown subcommand '" + words[0] + " " + words[1] + "'" +
                (guess.empty() ? "" : ": did you mean '" + words[0] + " " + guess + "'?");
      problems.push_back(
          {"SUBCOMMAND", "unknown subcommand '" + words[1] + "'", "one of: " + names_of(group, 1)});
    }
    if (!json) {
      std::cerr << "pitwall " << words[0] << ": " << message << "\n\nSubcommands:\n";
      print_commands(group, std::cerr);
      return 2;
    }
    return fail(json, words[0], 2, message, problems);
  }
  std::vector<std::string> names;
  for (const auto& c : commands) {
    names.push_back(c.spec.path);
    const auto first = path_words(c.spec.path)[0];
    if (std::find(names.begin(), names.end(), first) == names.end()) names.push_back(first);
  }
  const std::string guess = pitwall::cli::nearest(words[0], names);
  const std::string message = "unknown command '" + words[0] + "'" +
                              (guess.empty() ? "" : ": did you mean '" + guess + "'?");
  if (!json) {
    std::cerr << "pitwall: " << message << "\n\n";
    print_overview(commands, std::cerr);
    return 2;
  }
  return fail(json, "", 2, message,
              {{"COMMAND", "unknown command '" + words[0] + "'", "see 'pitwall --help'"}});
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> words(argv + 1, argv + argc);
  const auto commands = all_commands();
  const bool json = wants_json(words);
  if (words.empty() || words[0] == "--help" || words[0] == "-h" || words[0] == "help") {
    print_overview(commands, std::cout);
    return words.empty() ? 2 : 0;
  }
  if (words[0] == "--version") {
    std::cout << "pitwall " << pitwall::api::kVersion << "\n";
    return 0;
  }
  // Longest matching command path wins ("track import" before "track").
  const Command* match = nullptr;
  std::size_t match_words = 0;
  for (const auto& c : commands) {
    const auto path = path_words(c.spec.path);
    if (path.size() > words.size() || path.size() <= match_words) continue;
    if (std::equal(path.begin(), path.end(), words.begin())) {
      match = &c;
      match_words = path.size();
    }
  }
  if (match == nullptr) return no_command(commands, words, json);
  try {
    const std::vector<std::string> rest(words.begin() + static_cast<long>(match_words),
                                        words.end());
    const auto args = pitwall::cli::Args::parse(match->spec, rest);
    if (args.help()) {
      std::cout << pitwall::cli::help_text(match->spec);
      return 0;
    }
    return match->run(args, std::cout);
  } catch (const pitwall::engine::InputError& e) {
    return fail(json, match->spec.path, 2, "invalid input", e.problems());
  } catch (const std::exception& e) {
    return fail(json, match->spec.path, 1, e.what(), {});
  }
}
