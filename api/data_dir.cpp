#include "api/data_dir.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <vector>

#include "engine/model/error.hpp"

namespace pitwall::api {
namespace {

namespace fs = std::filesystem;

std::string name_rule() {
  return "1.." + std::to_string(kBuiltinNameMax) + " characters of [a-z0-9._-]";
}

std::optional<fs::path> env_path(const char* name) {
  if (const char* env = std::getenv(name); env != nullptr && *env != '\0') return fs::path(env);
  return std::nullopt;
}

// The folder of the running executable (empty if /proc is not mounted).
fs::path exe_dir() {
  std::error_code ec;
  const auto exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

// The path in the build tree's marker file `name` (relative to the marker's folder), looked for in
// `dir` and each folder above it; nullopt when there is none.
std::optional<fs::path> build_tree_marker(fs::path dir, const char* name) {
  std::error_code ec;
  while (!dir.empty()) {
    const auto marker = dir / name;
    if (fs::is_regular_file(marker, ec)) {
      std::ifstream in(marker);
      std::string line;
      if (std::getline(in, line) && !line.empty()) return (dir / line).lexically_normal();
    }
    if (dir == dir.root_path()) break;
    dir = dir.parent_path();
  }
  return std::nullopt;
}

struct Located {
  fs::path data;       // data_dir() without $PITWALL_DATA_DIR
  fs::path resources;  // resource_dir()
  std::optional<fs::path> shared;
};

// Found once: the executable does not move while it runs.
const Located& located() {
  static const Located where = [] {
    Located l;
    const auto dir = exe_dir();
    const auto installed = (dir / ".." / "share" / "pitwall").lexically_normal();
    std::error_code ec;
    if (!dir.empty() && fs::is_directory(installed / "data", ec)) {
      l.resources = installed;
    } else if (auto data = build_tree_marker(dir, "pitwall-data-dir")) {
      l.resources = data->parent_path();
    } else {
      l.resources = installed;
    }
    l.data = l.resources / "data";
    l.shared = build_tree_marker(dir, "pitwall-shared-dir");
    return l;
  }();
  return where;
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
  if (auto env = env_path("PITWALL_DATA_DIR")) return *env;
  return located().data;
}

std::filesystem::path resource_dir() {
  return located().resources;
}

std::filesystem::path shared_dir() {
  if (auto env = env_path("PITWALL_SHARED_DIR")) return *env;
  if (located().shared) return *located().shared;
  return fs::path("..") / "shared";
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
  auto path = dir / (name + ".json");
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
