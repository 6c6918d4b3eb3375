#pragma once
// Small text utilities the tests share: a file's whole content and counting a fragment.
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace pitwall::testing {

// The whole file; throws when it cannot be opened, so a missing output fails the test loudly
// instead of reading as an empty document.
inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// How often `what` occurs in `text` (overlapping occurrences counted).
inline std::size_t count_occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

}  // namespace pitwall::testing
