#pragma once
// The path of the running pitwall binary, for starting its own worker processes.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace pitwall::cli {

inline std::string self_exe() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the pitwall binary: " + ec.message());
  return p.string();
}

}  // namespace pitwall::cli
