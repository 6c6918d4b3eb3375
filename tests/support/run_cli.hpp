#pragma once
// Runs the real pitwall binary (PITWALL_CLI_PATH) through a shell and captures its exit code
// and output, for the end-to-end tests of every command.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace pitwall::testing {

struct CliRun {
  int code = -1;    // exit code; -1 when the process did not exit normally
  std::string out;  // stdout, and stderr too when merge_stderr
};

inline CliRun run_cli(const std::string& args, bool merge_stderr = true) {
  const std::string cmd =
      std::string(PITWALL_CLI_PATH) + " " + args + (merge_stderr ? " 2>&1" : " 2>/dev/null");
  CliRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace pitwall::testing
