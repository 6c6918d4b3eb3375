#include "api/data_dir.hpp"

#include <algorithm>
#include <cstdlib>
#include <vector>

#include "engine/model/error.hpp"

namespace pitwall::api {
namespace {

std::string name_rule() {
  return "1.." + std::to_string(kBuiltinNameMax) + " characters of [a-z0-9._-]";
}

}  // namespace

bool is_plain_name(const std::string& name) {
  return !name.empty() && name.size() <= kBuiltinNameMax &&
         std::all_of(name.begin(), name.end(), [](unsigned char c) {
           return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
                  c == '-';
         });
}

void check_name(const std::string& name, const std::string& field) {
  if (!is_plain_name(name)) throw engine::InputError(field, "is not a valid name", name_rule());
}

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("PITWALL_DATA_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return PITWALL_DEFAULT_DATA_DIR;
}

std::filesystem::path shared_dir() {
  return std::filesystem::path(PITWALL_DEFAULT_SHARED_DIR).lexically_normal();
}

std::filesystem::path cache_dir() {
  std::filesystem::path dir;
  if (const char* env = std::getenv("PITWALL_CACHE_DIR"); env != nullptr && *env != '\0') {
    dir = env;
  } else if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg != '\0') {
    dir = std::filesystem::path(xdg) / "pitwall";
  } else if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    dir = std::filesystem::path(home) / ".cache" / "pitwall";
  } else {
    dir = std::filesystem::temp_directory_path() / "pitwall-cache";
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    throw engine::InputError("PITWALL_CACHE_DIR",
                             "cannot create cache folder " + dir.string() + ": " + ec.message());
  }
  return dir;
}

std::filesystem::path builtin_file(const std::string& kind, const std::string& name,
                                   const std::string& field) {
  // A name becomes a file name under data_dir(): checked before it touches the file system (a
  // name longer than NAME_MAX made is_regular_file throw, with the absolute path in its text).
  if (!is_plain_name(name)) {
    throw engine::InputError(field, "is not a valid built-in name", name_rule());
  }
  const auto dir = data_dir() / kind;
  const auto path = dir / (name + ".json");
  std::error_code exists_ec;
  if (std::filesystem::is_regular_file(path, exists_ec)) return path;
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  throw engine::InputError(field, "no built-in " + kind + " named '" + name + "'",
                           known.empty() ? "none found" : "one of: " + known);
}

}  // namespace pitwall::api
