#pragma once
// What a request body may name over HTTP: built-in names (data/) and the ids of objects stored
// through the API (tracks, cars, regulation sets, maps) -- never a file path of the server's
// machine. Stored ids are replaced by the files the service keeps them in, so the use cases
// (which take names or files) read them like any other; an inline grid object of a map request
// is stored the same way. Anything that looks like a path is a 400 naming the field.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "server/context.hpp"

namespace pitwall::server {

// The file a stored object of `kind` (track, car, regulations, grid) is kept in (its folder is
// made; storage::StorageError when it cannot be).
std::filesystem::path stored_file(const Context& ctx, const std::string& kind,
                                  const std::string& id, const std::string& extension);

// Writes a stored file whole or not at all: `text` is refused with 413 payload-too-large
// naming `pointer` (the request member it comes from) and the limit when it is larger than
// config.limits.max_stored_file_bytes, before anything is written; otherwise it goes to a
// temporary file beside `path`, synced, renamed over `path`. Any failure (a full disk, a
// folder that cannot be written) removes the temporary file and throws storage::StorageError,
// whose text (with the paths) is logged, never answered.
void write_stored_file(const Context& ctx, const std::filesystem::path& path,
                       const std::string& text, const std::string& pointer);

// Whether a file can be made in the stored files' folder now (readiness): one is created,
// written and removed.
bool files_dir_writable(const Context& ctx);

// The name a stored object carries (a track's, car's, regulation set's, grid's or fitted
// car's `name`): the rule of built-in names (api::check_name), so that every name the service
// lists is bounded and plain. `field` names it in the InputError ("request body: grid/name").
void check_stored_name(const nlohmann::json& name, const std::string& field);

// Rewrites body["track" | "car" | "regulations" | "maps"/* | "grid"] in place (and refuses a
// path as body["adaptive"]["validation_grid"]); `path` is the
// body's JSON pointer for error messages ("" for the top level).
void resolve_references(Context& ctx, nlohmann::json& body, const std::string& path = "");

}  // namespace pitwall::server
