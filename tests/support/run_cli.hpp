#pragma once
// Runs the real pitwall binary (PITWALL_CLI_PATH) and captures its exit code and output, for the
// tests of every command that go through the binary the way a user does: through a shell, so
// `args` may quote, redirect and pipe.
#include <string>

namespace pitwall::testing {

// Where the command's stderr goes.
enum class Stderr {
  kMerged,     // into CliRun::out, interleaved as a terminal would show it
  kSeparate,   // into CliRun::err, so that stdout stays a parseable document
  kDiscarded,  // nowhere
};

struct CliRun {
  int code = -1;    // exit code; -1 when the process did not exit normally (a signal)
  std::string out;  // stdout, and stderr too with Stderr::kMerged
  std::string err;  // stderr with Stderr::kSeparate, empty otherwise
};

CliRun run_cli(const std::string& args, Stderr stderr_to = Stderr::kMerged);

// `pitwall <args>` as a terminal shows it (stderr merged), the tests' shorthand.
inline CliRun pitwall(const std::string& args) {
  return run_cli(args);
}

}  // namespace pitwall::testing
