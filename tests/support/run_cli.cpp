#include "tests/support/run_cli.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace pitwall::testing {

namespace {

// A fresh file for the command's stderr: tests run in parallel (ctest -j) and a name of its own
// keeps one run from reading another's errors.
std::string stderr_file() {
  std::string path =
      (std::filesystem::temp_directory_path() / "pitwall-cli-stderr-XXXXXX").string();
  const int fd = ::mkstemp(path.data());
  if (fd < 0) throw std::runtime_error("run_cli: cannot create a file for stderr in " + path);
  ::close(fd);
  return path;
}

}  // namespace

CliRun run_cli(const std::string& args, Stderr stderr_to) {
  std::string err_path;
  std::string redirect = " 2>&1";
  if (stderr_to == Stderr::kSeparate) {
    err_path = stderr_file();
    redirect = " 2>'" + err_path + "'";
  } else if (stderr_to == Stderr::kDiscarded) {
    redirect = " 2>/dev/null";
  }
  const std::string cmd = std::string(PITWALL_CLI_PATH) + " " + args + redirect;
  CliRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p != nullptr) {
    std::array<char, 4096> buf{};
    std::size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
    const int status = ::pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  if (!err_path.empty()) {
    std::ifstream in(err_path);
    r.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    std::filesystem::remove(err_path);
  }
  return r;
}

}  // namespace pitwall::testing
