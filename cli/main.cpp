// pitwall: the command-line front end. It parses flags, calls the same use-case functions the
// server calls, and prints their reports as a table, JSON or CSV.
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "api/version.hpp"
#include "cli/command.hpp"
#include "engine/model/error.hpp"

namespace pitwall::cli {
std::vector<Command> serve_commands();  // cmd_serve.cpp
}  // namespace pitwall::cli

namespace {

std::vector<pitwall::cli::Command> all_commands() {
  std::vector<pitwall::cli::Command> all;
  for (auto* group :
       {&pitwall::cli::track_commands, &pitwall::cli::lap_commands, &pitwall::cli::map_commands,
        &pitwall::cli::worker_commands, &pitwall::cli::validate_commands,
        &pitwall::cli::race_commands, &pitwall::cli::car_commands, &pitwall::cli::serve_commands}) {
    for (auto& c : (*group)()) all.push_back(std::move(c));
  }
  return all;
}

void print_overview(const std::vector<pitwall::cli::Command>& commands, std::ostream& out) {
  out << "pitwall - minimum-race-time energy allocation for hybrid race cars\n\n"
         "Usage: pitwall COMMAND [flags]   (pitwall COMMAND --help for its flags)\n"
         "       pitwall --version\n\nCommands:\n";
  for (const auto& c : commands) {
    std::string left = "  " + c.spec.path;
    if (left.size() < 20) left.resize(20, ' ');
    out << left << " " << c.spec.summary << "\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> words(argv + 1, argv + argc);
  const auto commands = all_commands();
  if (words.empty() || words[0] == "--help" || words[0] == "-h" || words[0] == "help") {
    print_overview(commands, std::cout);
    return words.empty() ? 2 : 0;
  }
  if (words[0] == "--version") {
    std::cout << "pitwall " << pitwall::api::kVersion << "\n";
    return 0;
  }
  // Longest matching command path wins ("track import" before "track").
  const pitwall::cli::Command* match = nullptr;
  std::size_t match_words = 0;
  for (const auto& c : commands) {
    std::vector<std::string> path;
    for (std::size_t b = 0, e; b < c.spec.path.size(); b = e + 1) {
      e = c.spec.path.find(' ', b);
      if (e == std::string::npos) e = c.spec.path.size();
      path.push_back(c.spec.path.substr(b, e - b));
    }
    if (path.size() > words.size() || path.size() <= match_words) continue;
    if (std::equal(path.begin(), path.end(), words.begin())) {
      match = &c;
      match_words = path.size();
    }
  }
  if (match == nullptr) {
    std::cerr << "pitwall: unknown command '" << words[0] << "'\n\n";
    print_overview(commands, std::cerr);
    return 2;
  }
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
    std::cerr << "pitwall " << match->spec.path << ": invalid input\n" << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "pitwall " << match->spec.path << ": " << e.what() << "\n";
    return 1;
  }
}
