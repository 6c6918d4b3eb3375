#include "server/references.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "api/content_hash.hpp"
#include "api/data_dir.hpp"
#include "api/map_grid.hpp"
#include "server/http_util.hpp"
#include "server/problem.hpp"
#include "storage/database.hpp"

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
// ("bahrain", "f1-2021"), so those need no database lookup (which costs a tenth of a cached plan).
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
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw storage::StorageError("cannot create " + dir.string() + ": " + ec.message());
  return dir / (id + extension);
}

void write_stored_file(const Context& ctx, const fs::path& path, const std::string& text,
                       const std::string& pointer) {
  const auto limit = ctx.config.limits.max_stored_file_bytes;
  if (text.size() > limit) {
    const auto message = "makes a file of " + std::to_string(text.size()) + " bytes";
    Problem p =
        make_problem(413, "payload-too-large", "Payload too large",
                     (pointer.empty() ? std::string("the body") : pointer) + " " + message +
                         "; stored files are limited to " + std::to_string(limit) + " bytes");
    p.errors =
        json::array({{{"path", pointer},
                      {"field", "request body" + (pointer.empty() ? "" : ": " + pointer.substr(1))},
                      {"message", message},
                      {"limit", "<= " + std::to_string(limit) + " bytes"}}});
    throw HttpError(p);
  }
  // Unique per writer: two equal requests at once must not write into one temporary file.
  const auto tmp = path.string() + "." + random_id() + ".tmp";
  const auto failed = [&](const std::string& what, int error) {
    ::unlink(tmp.c_str());
    throw storage::StorageError("cannot " + what + " " + tmp + ": " + std::strerror(error));
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) failed("create", errno);
  std::size_t done = 0;
  while (done < text.size()) {
    const auto n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : EIO;
      ::close(fd);
      failed("write", error);
    }
    done += static_cast<std::size_t>(n);
  }
  // Synced before it is renamed into place: the database row that names the file is
  // committed durably right after, so the file must be on disk before it.
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    failed("sync", error);
  }
  if (::close(fd) != 0) failed("close", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) failed("rename", errno);
  // And the rename itself (best effort: a folder that cannot be synced still holds the file).
  if (const int dir = ::open(path.parent_path().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
      dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

bool files_dir_writable(const Context& ctx) {
  const auto probe = (ctx.files_dir / (".ready-" + random_id())).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  // One byte: a full disk refuses the write (the create alone may still succeed).
  const bool written = ::write(fd, "x", 1) == 1;
  ::close(fd);
  ::unlink(probe.c_str());
  return written;
}

void check_stored_name(const json& name, const std::string& field) {
  api::check_name(name.is_string() ? name.get<std::string>() : std::string(), field);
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
      const auto at = "request body: " + (path.empty() ? "" : path.substr(1) + "/") + "grid";
      api::grid_from_json(g, at);
      check_stored_name(g["name"], at + "/name");
      const auto id = api::content_hash(g);
      const auto file = stored_file(ctx, "grid", id, ".json");
      std::error_code ec;
      if (!fs::exists(file, ec)) write_stored_file(ctx, file, g.dump() + "\n", path + "/grid");
      g = file.string();
    } else if (g.is_string() && looks_like_path(g.get<std::string>())) {
      bad_name(path + "/grid", "file paths are not accepted over HTTP; give a name or the grid");
    }
  }
  // An adaptive map build's validation grid: a built-in grid's name.
  if (body.contains("adaptive") && body["adaptive"].is_object()) {
    const auto& v = body["adaptive"];
    if (v.contains("validation_grid") && v["validation_grid"].is_string() &&
        looks_like_path(v["validation_grid"].get<std::string>()))
      bad_name(path + "/adaptive/validation_grid",
               "file paths are not accepted over HTTP; give a built-in grid's name");
  }
}

}  // namespace pitwall::server
