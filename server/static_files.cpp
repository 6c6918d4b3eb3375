#include "server/static_files.hpp"

#include <httplib.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>

#include "api/data_dir.hpp"
#include "server/http_util.hpp"

namespace pitwall::server {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxFileBytes = 8u << 20;  // the largest vendored file is ~150 kB

// Only these types are served; anything else in the folder (editor backups, notes) is 404.
std::optional<std::string> content_type(const fs::path& file) {
  static const std::map<std::string, std::string> types = {
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".json", "application/json"},
      {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"},
      {".LICENSE", "text/plain; charset=utf-8"}};
  const auto it = types.find(file.extension().string());
  if (it == types.end()) return std::nullopt;
  return it->second;
}

// A relative path of plain segments: no "..", ".", empty or hidden segment, no backslash or
// NUL (httplib has already %-decoded the path, so "%2e%2e" arrives here as "..").
bool plain_relative(const std::string& rel) {
  if (rel.empty() || rel.size() > 200 || rel.front() == '/') return false;
  std::size_t b = 0;
  while (b <= rel.size()) {
    const std::size_t e = std::min(rel.find('/', b), rel.size());
    const std::string seg = rel.substr(b, e - b);
    if (seg.empty() || seg.front() == '.') return false;
    for (const char c : seg) {
      if (c == '\\' || c == '\0' || static_cast<unsigned char>(c) < 0x20) return false;
    }
    b = e + 1;
  }
  return true;
}

// The file inside `root` (canonical) that `rel` names, or nothing: symbolic links that lead
// outside the folder are refused too.
std::optional<fs::path> resolve_inside(const fs::path& root, const std::string& rel) {
  if (!plain_relative(rel)) return std::nullopt;
  std::error_code ec;
  const fs::path file = fs::canonical(root / rel, ec);
  if (ec || !fs::is_regular_file(file, ec)) return std::nullopt;
  const auto& r = root.native();
  const auto& f = file.native();
  if (f.size() <= r.size() || f.compare(0, r.size(), r) != 0 || f[r.size()] != '/') {
    return std::nullopt;
  }
  return file;
}

void serve_file(const fs::path& root, const std::string& rel, const httplib::Request& req,
                httplib::Response& res) {
  const auto file = resolve_inside(root, rel);
  const auto type = file ? content_type(*file) : std::nullopt;
  std::error_code ec;
  const auto size = file ? fs::file_size(*file, ec) : 0;
  if (!file || !type || ec || size > kMaxFileBytes) {
    res.status = 404;  // the server's error handler answers a problem document
    return;
  }
  const auto mtime = fs::last_write_time(*file, ec).time_since_epoch().count();
  std::ostringstream etag;
  etag << '"' << std::hex << size << '-' << mtime << '"';
  // The vendored library changes only with scripts/install-dashboard.sh; the dashboard's own
  // files are revalidated on every load (cheap with the ETag), so an update shows at once.
  const bool vendored = rel.rfind("vendor/", 0) == 0;
  res.set_header("Cache-Control", vendored ? "public, max-age=86400" : "no-cache");
  res.set_header("X-Content-Type-Options", "nosniff");
  if (rel == "index.html") {
    // Everything the page loads comes from this server; the API is same-origin.
    res.set_header("Content-Security-Policy",
                   "default-src 'self'; img-src 'self' data: blob:; style-src 'self' "
                   "'unsafe-inline'; object-src 'none'; base-uri 'none'; frame-ancestors 'none'");
    res.set_header("Referrer-Policy", "no-referrer");
  }
  if (answer_not_modified(req, res, etag.str())) return;
  std::ifstream in(*file, std::ios::binary);
  std::ostringstream body;
  body << in.rdbuf();
  send_static(res, body.str(), *type);
}

}  // namespace

fs::path default_dashboard_dir() {
  if (const char* env = std::getenv("PITWALL_DASHBOARD_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  std::error_code ec;
  auto beside_data = api::data_dir().parent_path() / "server" / "dashboard";
  if (fs::is_regular_file(beside_data / "index.html", ec)) return beside_data;
  return api::resource_dir() / "server" / "dashboard";
}

void mount_dashboard(httplib::Server& http, const fs::path& dir, RouteTable* routes) {
  std::error_code ec;
  fs::path root = fs::canonical(dir, ec);
  if (ec) root = fs::absolute(dir, ec);  // served as 404s until the folder exists
  const auto get = [&](const std::string& pattern, const std::string& route, Handler handler) {
    if (routes != nullptr) routes->add(pattern, route, "GET");
    http.Get(pattern, std::move(handler));
  };
  get("/", "/", [root](const httplib::Request& req, httplib::Response& res) {
    request_state().route = "/";
    serve_file(root, "index.html", req, res);
  });
  get("/dashboard", "/dashboard", [](const httplib::Request&, httplib::Response& res) {
    request_state().route = "/dashboard";
    res.status = 301;
    res.set_header("Location", "/");
  });
  get("/dashboard/(.+)", "/dashboard/{file}",
      [root](const httplib::Request& req, httplib::Response& res) {
        request_state().route = "/dashboard/{file}";
        serve_file(root, req.matches[1].str(), req, res);
      });
}

}  // namespace pitwall::server
