#include "api/data_dir.hpp"

#include <algorithm>
#include <cstdlib>
#include <vector>

#include "engine/model/error.hpp"

namespace pitwall::api {

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("PITWALL_DATA_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return PITWALL_DEFAULT_DATA_DIR;
}

std::filesystem::path builtin_file(const std::string& kind, const std::string& name,
                                   const std::string& field) {
  const auto dir = data_dir() / kind;
  const auto path = dir / (name + ".json");
  if (std::filesystem::is_regular_file(path)) return path;
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  throw engine::InputError(field, "no built-in " + kind + " named '" + name + "' in " +
                                      dir.string(),
                           known.empty() ? "none found" : "one of: " + known);
}

}  // namespace pitwall::api
