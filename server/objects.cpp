#include "server/objects.hpp"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <vector>

#include "api/content_hash.hpp"
#include "api/version.hpp"

namespace pitwall::server {

using nlohmann::json;

namespace {
// Parsed once (a plan's result is ~50 kB: parsing it twice costs a third of a cached answer).
json parse_or_null(const std::string& text) {
  auto doc = json::parse(text, nullptr, false);
  return doc.is_discarded() ? json() : doc;
}

std::mutex g_roots_mutex;
std::vector<std::string> g_roots;  // folder prefixes, each ending in '/'
std::atomic<std::uint64_t> g_roots_version{0};

std::vector<std::string> roots() {
  std::lock_guard lock(g_roots_mutex);
  return g_roots;
}

void hide_paths(json& node, const std::vector<std::string>& prefixes) {
  if (node.is_object()) {
    if (node.contains("map_id")) {
      node.erase("file");
      node.erase("database");
    }
    for (auto& [key, value] : node.items()) hide_paths(value, prefixes);
  } else if (node.is_array()) {
    for (auto& value : node) hide_paths(value, prefixes);
  } else if (node.is_string()) {
    const auto& text = node.get_ref<const std::string&>();
    for (const auto& p : prefixes) {
      if (text.rfind(p, 0) == 0) {
        node = std::filesystem::path(text).stem().string();
        return;
      }
    }
  }
}

}  // namespace

void add_private_root(const std::filesystem::path& dir) {
  std::error_code ec;
  const auto absolute = std::filesystem::absolute(dir, ec);
  std::lock_guard lock(g_roots_mutex);
  for (auto p : {dir.lexically_normal().string(), absolute.lexically_normal().string()}) {
    while (p.size() > 1 && p.back() == '/') p.pop_back();
    if (p.empty() || p == "." || p == "/") continue;
    p += '/';
    if (std::find(g_roots.begin(), g_roots.end(), p) == g_roots.end()) {
      g_roots.push_back(p);
      ++g_roots_version;
    }
  }
}

std::uint64_t private_roots_version() {
  return g_roots_version.load();
}

json public_document(json doc) {
  hide_paths(doc, roots());
  return doc;
}

std::string hide_paths_in_text(std::string text) {
  // A path in a message ends where the sentence goes on: at a space, a quote, a colon
  // ("file.csv: line 3"), a comma or a bracket.
  static constexpr const char* kEnds = " \t\r\n'\"`,;:()[]{}<>";
  for (const auto& root : roots()) {
    for (auto at = text.find(root); at != std::string::npos; at = text.find(root, at)) {
      const auto end = std::min(text.find_first_of(kEnds, at), text.size());
      const auto stem = std::filesystem::path(text.substr(at, end - at)).stem().string();
      text.replace(at, end - at, stem);
      at += stem.size();
    }
  }
  return text;
}

json object_json(const storage::ObjectRecord& o) {
  return {{"id", o.id},
          {"kind", o.kind},
          {"inputs_hash", o.inputs_hash},
          {"status", o.status},
          {"created_at", o.created_at},
          {"updated_at", o.updated_at},
          {"request", parse_or_null(o.request_json)},
          {"result", public_document(parse_or_null(o.result_json))}};
}

json job_json(const storage::JobRecord& j) {
  return {{"id", j.id},
          {"kind", j.kind},
          {"state", j.state},
          {"progress_pct", j.progress_pct},
          {"done", j.done},
          {"total", j.total},
          {"eta_s", j.eta_s ? json(*j.eta_s) : json()},
          {"result_url", j.result_url.empty() ? json() : json(j.result_url)},
          {"error", parse_or_null(j.error_json)},
          {"object_id", j.object_id},
          {"detail", parse_or_null(j.detail_json)},
          {"created_at", j.created_at},
          {"updated_at", j.updated_at}};
}

std::string inputs_hash_of(const std::string& kind, const json& request) {
  return api::content_hash({{"kind", kind},
                            {"request", request},
                            {"software", "pitwall " + std::string(api::kVersion)}});
}

bool job_finished(const std::string& state) {
  return state == "succeeded" || state == "failed" || state == "cancelled";
}

}  // namespace pitwall::server
