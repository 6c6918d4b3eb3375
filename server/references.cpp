#include "server/references.hpp"

#include <fstream>

#include "api/content_hash.hpp"
#include "api/map_grid.hpp"
#include "server/problem.hpp"

namespace pitwall::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

[[noreturn]] void bad_name(const std::string& pointer, const std::string& why) {
  Problem p =
      make_problem(400, "invalid-field", "The request has invalid fields", pointer + ": " + why);
  p.errors = json::array({{{"path", pointer},
                           {"field", pointer},
                           {"message", why},
                           {"limit", "a built-in name or the id of a stored object"}}});
  throw HttpError(p);
}

bool looks_like_path(const std::string& s) {
  return s.find('/') != std::string::npos || s.find('\\') != std::string::npos ||
         s.find("..") != std::string::npos || s.rfind('~', 0) == 0 ||
         (s.size() > 4 && (s.ends_with(".json") || s.ends_with(".csv")));
}

// Stored objects' ids are lowercase hex (content hashes, random ids); built-in names never are
// ("bahrain", "f1-2021"), so those need no database lookup (it was a tenth of a cached plan).
bool could_be_id(const std::string& s) {
  return !s.empty() && s.size() <= 64 &&
         s.find_first_not_of("0123456789abcdef") == std::string::npos;
}

// A stored object's file when `name` is its id, else the name unchanged (a built-in).
void resolve_one(Context& ctx, json& value, const std::string& kind, const std::string& pointer) {
  if (!value.is_string()) return;  // inline documents and wrong types: the use case says
  const auto name = value.get<std::string>();
  if (looks_like_path(name)) bad_name(pointer, "file paths are not accepted over HTTP");
  if (!could_be_id(name)) return;
  if (auto o = ctx.store.find_object(kind, name)) {
    const auto result = json::parse(o->result_json, nullptr, false);
    const auto ext = result.is_object() ? result.value("file_extension", ".json") : ".json";
    value = stored_file(ctx, kind, name, ext).string();
  }
}

}  // namespace

fs::path stored_file(const Context& ctx, const std::string& kind, const std::string& id,
                     const std::string& extension) {
  const auto dir = ctx.files_dir / (kind == "regulations" ? "regulations" : kind + "s");
  fs::create_directories(dir);
  return dir / (id + extension);
}

void resolve_references(Context& ctx, json& body, const std::string& path) {
  if (!body.is_object()) return;
  for (const char* k : {"track", "car", "regulations"}) {
    if (body.contains(k)) {
      resolve_one(ctx, body[k], k == std::string("regulations") ? "regulations" : k,
                  path + "/" + k);
    }
  }
  if (body.contains("maps") && body["maps"].is_object()) {
    for (auto& [k, v] : body["maps"].items()) {
      if (v.is_string() && looks_like_path(v.get<std::string>())) {
        bad_name(path + "/maps/" + k, "file paths are not accepted over HTTP; give a map id");
      }
    }
  }
  if (body.contains("grid")) {
    auto& g = body["grid"];
    if (g.is_object()) {
      // Validated like a grid file, then kept under its content hash.
      api::grid_from_json(g, "request body: grid");
      const auto id = api::content_hash(g);
      const auto file = stored_file(ctx, "grid", id, ".json");
      if (!fs::exists(file)) {
        const auto tmp = file.string() + ".tmp";
        std::ofstream(tmp) << g.dump() << "\n";
        fs::rename(tmp, file);
      }
      g = file.string();
    } else if (g.is_string() && looks_like_path(g.get<std::string>())) {
      bad_name(path + "/grid", "file paths are not accepted over HTTP; give a name or the grid");
    }
  }
}

}  // namespace pitwall::server
