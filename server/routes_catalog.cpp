// Tracks, cars and regulation sets: the built-ins of data/ and the ones stored through the API
// (validated exactly as the files are, kept as files beside the database so that every use
// case reads them by their id).
#include <sys/stat.h>

#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>

#include "api/car_io.hpp"
#include "api/data_dir.hpp"
#include "api/json_fields.hpp"
#include "api/track_use_cases.hpp"
#include "server/http_util.hpp"
#include "server/objects.hpp"
#include "server/references.hpp"
#include "server/routes.hpp"

namespace pitwall::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kIdPattern = "([A-Za-z0-9._-]{1,100})";

std::vector<std::string> builtin_names(const std::string& kind) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(api::data_dir() / kind, ec)) {
    if (e.path().extension() == ".json") out.push_back(e.path().stem().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool is_builtin(const std::string& kind, const std::string& name) {
  const auto names = builtin_names(kind);
  return std::find(names.begin(), names.end(), name) != names.end();
}

// A track summary without the server's file paths.
json track_summary(const std::string& track) {
  auto doc = api::show_track({track, 5.0}).document;
  doc.erase("file");
  return doc;
}

const json& builtin_track_summary(const std::string& name) {
  static std::mutex mutex;
  static std::map<std::string, json> cache;
  std::lock_guard lock(mutex);
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, track_summary(name)).first;
  return it->second;
}

// One envelope for built-in and stored tracks, cars and regulation sets: the stored object's
// (objects.hpp) plus "builtin", with one shape of result per kind:
//   track: {"source": "built-in" | "racing-line csv" | "segment description", "summary"}
//   car, regulations: {"source": "built-in" | "request", "document": the file's content}
json catalog_json(const storage::ObjectRecord& o) {
  auto doc = object_json(o);
  doc["builtin"] = false;
  auto& r = doc["result"];
  if (r.is_object()) {
    r.erase("file_extension");  // how the server keeps the file, not the client's business
    if (o.kind != "track") {
      // The document as a file holds it (the request: validated, stored as sent), as a
      // built-in's is its file; POSTed back it is accepted.
      r["source"] = "request";
      r["document"] = doc["request"];
    }
  }
  return doc;
}

// A built-in (a file of data/): its id is its name, its inputs_hash that of the file's
// content, its times the file's; it was not requested, so "request" is null.
json builtin_json(const std::string& kind, const std::string& id, const fs::path& file,
                  json result) {
  const auto stamp = file_time_text(file);
  return {{"id", id},
          {"kind", kind},
          {"builtin", true},
          {"inputs_hash", inputs_hash_of(kind, api::read_json_file(file, id))},
          {"status", "ready"},
          {"created_at", stamp},
          {"updated_at", stamp},
          {"request", nullptr},
          {"result", std::move(result)}};
}

// Stores an object (201) or answers the equal one stored before (200).
void store_and_answer(Context& ctx, httplib::Response& res, storage::ObjectRecord o) {
  if (!ctx.store.insert_object(o)) {
    send_json(res, 200, catalog_json(*ctx.store.find_object_by_hash(o.kind, o.inputs_hash)));
    return;
  }
  res.set_header("Location", "/v1/" +
                                 std::string(o.kind == "track" ? "tracks"
                                             : o.kind == "car" ? "cars"
                                                               : "regulations") +
                                 "/" + o.id);
  send_json(res, 201, catalog_json(*ctx.store.find_object(o.kind, o.id)));
}

void register_track_routes(httplib::Server& http, Context& ctx) {
  add_route(http, ctx, Method::kGet, "/v1/tracks", "/v1/tracks",
            [&ctx](const httplib::Request&, httplib::Response& res) {
              json items = json::array();
              for (const auto& name : builtin_names("tracks")) {
                const auto& s = builtin_track_summary(name);
                items.push_back({{"id", name},
                                 {"name", s.value("name", name)},
                                 {"builtin", true},
                                 {"length_m", s.value("length_m", 0.0)},
                                 {"source", "built-in"}});
              }
              for (const auto& o : ctx.store.list_objects("track", 1000, 0)) {
                const auto r = json::parse(o.result_json);
                items.push_back({{"id", o.id},
                                 {"name", json::parse(o.request_json).value("name", "")},
                                 {"builtin", false},
                                 {"length_m", r["summary"].value("length_m", 0.0)},
                                 {"source", r.value("source", "")}});
              }
              send_json(res, 200, {{"items", items}});
            });
  add_route(http, ctx, Method::kGet, std::string("/v1/tracks/") + kIdPattern, "/v1/tracks/{id}",
            [&ctx](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              if (auto o = ctx.store.find_object("track", id)) {
                send_object_text(req, res, json_text(catalog_json(*o)), true);
              } else if (is_builtin("tracks", id)) {
                // A built-in's file may change with the installation: revalidated.
                send_object_text(
                    req, res,
                    json_text(builtin_json(
                        "track", id, api::data_dir() / "tracks" / (id + ".json"),
                        {{"source", "built-in"}, {"summary", builtin_track_summary(id)}})),
                    false);
              } else {
                not_found("track", id);
              }
            });
  add_route(
      http, ctx, Method::kPost, "/v1/tracks", "/v1/tracks",
      [&ctx](const httplib::Request& req, httplib::Response& res) {
        const auto body = json_body(req);
        std::vector<engine::FieldProblem> problems;
        api::JsonFields top(&body, "request body", "", problems);
        const auto name = top.text("name");
        const auto csv = top.optional_text("csv");
        const json* segments = top.member("segments");
        top.finish();
        if (csv.has_value() == (segments != nullptr)) {
          top.problem("csv", "give exactly one of csv (racing-line CSV text) and segments",
                      "csv | segments");
        }
        if (segments != nullptr && !segments->is_object()) {
          top.problem("segments", "must be a segment description object", "an object");
        }
        if (!problems.empty()) throw engine::InputError(problems);
        check_stored_name(body.value("name", json()), "request body: name");
        const auto hash = inputs_hash_of("track", body);
        if (auto o = ctx.store.find_object_by_hash("track", hash)) {
          send_json(res, 200, catalog_json(*o));
          return;
        }
        const std::string ext = csv ? ".csv" : ".json";
        const auto file = stored_file(ctx, "track", hash, ext);
        // Compact: the file is read by the server, not by people.
        write_stored_file(ctx, file, csv ? *csv : segments->dump() + "\n",
                          csv ? "/csv" : "/segments");
        json summary;
        try {
          summary = track_summary(file.string());
        } catch (const engine::InputError& e) {
          std::error_code ec;
          fs::remove(file, ec);
          // Problems name the stored file ("<hash>.json: segments[0].length_m",
          // "<hash>.csv:17 column x_m"): say the request's member instead, a CSV line
          // in the message.
          const std::string stored_name = file.filename().string();
          std::vector<engine::FieldProblem> named;
          for (auto p : e.problems()) {
            const auto at = p.field.find(stored_name);
            const std::string rest =
                at == std::string::npos ? std::string() : p.field.substr(at + stored_name.size());
            if (csv) {
              p.field = "request body: csv";
              if (rest.size() > 1 && rest[0] == ':')
                p.message = "line " + rest.substr(1) + ": " + p.message;
            } else {
              p.field = "request body: segments" +
                        (rest.rfind(": ", 0) == 0 ? "/" + rest.substr(2) : std::string());
            }
            named.push_back(p);
          }
          throw engine::InputError(named);
        } catch (...) {
          // Not a track: no file stays behind for it.
          std::error_code ec;
          fs::remove(file, ec);
          throw;
        }
        summary["name"] = name;
        storage::ObjectRecord o;
        o.id = hash;
        o.kind = "track";
        o.inputs_hash = hash;
        o.request_json = body.dump();
        o.result_json = json{
            {"source", csv ? "racing-line csv" : "segment description"},
            {"file_extension", ext},
            {"summary",
             summary}}.dump();
        store_and_answer(ctx, res, o);
      },
      Creates::kYes);
}

// Cars and regulation sets: the body is the file's content.
void register_document_routes(httplib::Server& http, Context& ctx, const std::string& kind,
                              const std::string& plural) {
  add_route(http, ctx, Method::kGet, "/v1/" + plural, "/v1/" + plural,
            [&ctx, kind, plural](const httplib::Request&, httplib::Response& res) {
              json items = json::array();
              for (const auto& name : builtin_names(plural)) {
                items.push_back({{"id", name}, {"name", name}, {"builtin", true}});
              }
              for (const auto& o : ctx.store.list_objects(kind, 1000, 0)) {
                items.push_back({{"id", o.id},
                                 {"name", json::parse(o.request_json).value("name", o.id)},
                                 {"builtin", false}});
              }
              send_json(res, 200, {{"items", items}});
            });
  add_route(http, ctx, Method::kGet, "/v1/" + plural + "/" + kIdPattern, "/v1/" + plural + "/{id}",
            [&ctx, kind, plural](const httplib::Request& req, httplib::Response& res) {
              const std::string id = req.matches[1];
              if (auto o = ctx.store.find_object(kind, id)) {
                send_object_text(req, res, json_text(catalog_json(*o)), true);
              } else if (is_builtin(plural, id)) {
                const auto path = api::data_dir() / plural / (id + ".json");
                send_object_text(
                    req, res,
                    json_text(builtin_json(
                        kind, id, path,
                        {{"source", "built-in"}, {"document", api::read_json_file(path, id)}})),
                    false);
              } else {
                not_found(kind == "car" ? "car" : "regulation set", id);
              }
            });
  add_route(
      http, ctx, Method::kPost, "/v1/" + plural, "/v1/" + plural,
      [&ctx, kind](const httplib::Request& req, httplib::Response& res) {
        const auto body = json_body(req);
        json canonical;
        if (kind == "car") {
          canonical = api::to_json(api::car_from_json(body, "request body"));
        } else {
          canonical = api::to_json(api::regulations_from_json(body, "request body"));
        }
        check_stored_name(body.value("name", json()), "request body: name");
        const auto hash = inputs_hash_of(kind, body);
        if (auto o = ctx.store.find_object_by_hash(kind, hash)) {
          send_json(res, 200, catalog_json(*o));
          return;
        }
        write_stored_file(ctx, stored_file(ctx, kind, hash, ".json"), body.dump() + "\n", "");
        storage::ObjectRecord o;
        o.id = hash;
        o.kind = kind;
        o.inputs_hash = hash;
        o.request_json = body.dump();
        o.result_json =
            json{{"source", "request"}, {"file_extension", ".json"}, {"document", canonical}}
                .dump();
        store_and_answer(ctx, res, o);
      },
      Creates::kYes);
}

}  // namespace

void register_catalog_routes(httplib::Server& http, Context& ctx) {
  register_track_routes(http, ctx);
  register_document_routes(http, ctx, "car", "cars");
  register_document_routes(http, ctx, "regulations", "regulations");
}

}  // namespace pitwall::server
