#pragma once
// The dashboard's static files: GET / answers server/dashboard/index.html and
// GET /dashboard/<file> the other files of that folder (ES modules, CSS, SVG and the plotting
// library that scripts/install-dashboard.sh vendors into vendor/), with their Content-Type and
// Cache-Control. Paths that leave the folder, hidden files and unknown file types are 404.
#include <filesystem>

namespace httplib {
class Server;
}

namespace pitwall::server {

// $PITWALL_DASHBOARD_DIR if set, else server/dashboard beside the data/ folder, else the shipped
// one (api::resource_dir(): the installed share/pitwall or the source tree).
std::filesystem::path default_dashboard_dir();

class RouteTable;

// `routes`, when given, learns the dashboard's paths as they are registered (405 and OPTIONS).
void mount_dashboard(httplib::Server& http, const std::filesystem::path& dir,
                     RouteTable* routes = nullptr);

}  // namespace pitwall::server
