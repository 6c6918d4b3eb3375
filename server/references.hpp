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

// The file a stored object of `kind` (track, car, regulations, grid) is kept in.
std::filesystem::path stored_file(const Context& ctx, const std::string& kind,
                                  const std::string& id, const std::string& extension);

// Rewrites body["track" | "car" | "regulations" | "maps"/* | "grid"] in place; `path` is the
// body's JSON pointer for error messages ("" for the top level).
void resolve_references(Context& ctx, nlohmann::json& body, const std::string& path = "");

}  // namespace pitwall::server
