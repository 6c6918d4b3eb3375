#pragma once
// The service tests' fixture: the real server (server/server.hpp) on a thread on 127.0.0.1 with
// an ephemeral port, a temporary database and real `pitwall worker` processes (PITWALL_CLI_PATH),
// plus a raw-socket client for requests httplib::Client would not send (chunked, lying
// Content-Length). The synthetic Bahrain map of the race API tests is put in the cache, so race
// plans find it by their inputs; the shipped maps (data/maps) are hidden from the test process
// and every process it starts (tests/support/isolated_data_dir.hpp, via race_api_support.hpp).
// Eigen first: httplib.h pulls in <resolv.h>, whose _res macro breaks Eigen's headers.
#include "tests/api/race_api_support.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "server/compute_queue.hpp"
#include "server/context.hpp"
#include "server/objects.hpp"
#include "server/server.hpp"

namespace pitwall::server_test {

namespace fs = std::filesystem;
using nlohmann::json;

// The inputs of the shipped data/maps/bahrain-default.json (the defaults of POST /v1/maps).
inline json shipped_map_inputs() {
  return {{"track", "bahrain"},
          {"car", "f1-2021"},
          {"regulations", "f1-2014-2021"},
          {"grid", "default"},
          {"variant", "nominal"}};
}

// Writes the synthetic nominal Bahrain map where resolve_race looks it up by its inputs (the
// cache of race_api_test::map_files(), which also sets PITWALL_CACHE_DIR and a PITWALL_DATA_DIR
// without the shipped maps, inherited by every server and worker process started after it).
// Its inputs, hence its id, are those of the shipped bahrain-default map. Returns its file.
inline fs::path put_synthetic_map_in_cache() {
  const auto maps = race_api_test::map_files().dir / "cache" / "maps";
  fs::create_directories(maps);
  return race_api_test::write_map(maps, "bahrain-nominal-by-inputs",
                                  race_api_test::provenance("bahrain", "f1-2021", "nominal"));
}

// Empty when the server behind `c` answers the shipped map's inputs with `own` (the map the test
// wrote), else what went wrong: with the shipped data/maps visible to the server, it finds that
// map first and serves it instead. Cancels the build job a 202 would have started.
inline std::string shipped_map_shadows_own(httplib::Client& c, const fs::path& own) {
  const auto r = c.Post("/v1/maps", shipped_map_inputs().dump(), "application/json");
  if (!r) return "POST /v1/maps: no answer";
  const auto answer = json::parse(r->body, nullptr, false);
  if (!answer.is_object()) return "POST /v1/maps: not a JSON object: " + r->body;
  if (r->status == 202) {
    const auto job = answer.value("job", json::object());
    const std::string job_id = job.is_object() ? job.value("id", "") : "";
    c.Post(("/v1/jobs/" + job_id + "/cancel").c_str(), "", "application/json");
    return "POST /v1/maps: 202, the test's map was not found (build job cancelled)";
  }
  if (r->status != 200) return "POST /v1/maps: " + std::to_string(r->status) + " " + r->body;
  const std::string id = answer.value("id", "");
  const auto d = c.Get(("/v1/maps/" + id + "/download").c_str());
  if (!d || d->status != 200) return "GET /v1/maps/" + id + "/download failed";
  std::ifstream in(own);
  const auto served = json::parse(d->body, nullptr, false);
  if (served != json::parse(in, nullptr, false)) {
    const auto prov = served.value("provenance", json::object());
    return "map " + id + " served is not the test's " + own.string() + " but one made by " +
           prov.value("software", "?") + " " + prov.value("solver", "?");
  }
  return "";
}

// A fresh directory `name` under the tests' data folder and a server config on an ephemeral
// port with its database there and `pitwall worker` processes.
inline server::ServerConfig test_server_config(const fs::path& dir, std::size_t workers) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  server::ServerConfig c;
  c.port = 0;
  c.db_path = (dir / "service.db").string();
  c.worker_argv = {PITWALL_CLI_PATH, "worker"};
  c.workers = workers;
  return c;
}

// Occupies `n` compute slots with 60 s sleep tasks, each running before the next is submitted
// (tasks beyond the workers then wait in the queue). Cancel and wait for them to free the slots.
inline std::vector<server::ComputeQueue::TicketPtr> hold_compute_slots(server::ComputeQueue& q,
                                                                       std::size_t n) {
  std::vector<server::ComputeQueue::TicketPtr> held;
  server::ComputeTask sleep;
  sleep.line = R"({"kind": "sleep", "seconds": 60})";
  for (std::size_t i = 0; i < n; ++i) {
    held.push_back(q.submit(sleep));
    if (!held.back()) break;
    // Until the worker has taken it (60 s: a loaded machine starts processes slowly).
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (q.running() < std::min(i + 1, q.workers()) && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return held;
}

struct TestServer {
  fs::path dir;
  fs::path own_map;  // the synthetic nominal map, found by the shipped map's inputs
  std::unique_ptr<server::Server> server;
  std::thread thread;
  int port = -1;

  // `tune` may change the config (limits, timeouts) before the server starts.
  explicit TestServer(const std::string& name, std::size_t workers = 2, std::size_t queue = 2,
                      const std::string& token = "",
                      const std::function<void(server::ServerConfig&)>& tune = {}) {
    // Before the server and its workers start: they inherit the isolated environment.
    own_map = put_synthetic_map_in_cache();
    dir = race_api_test::map_files().dir / name;
    server::ServerConfig c = test_server_config(dir, workers);
    c.queue_limit = queue;
    c.token = token;
    c.openapi_path = (dir / "openapi.yaml").string();
    if (tune) tune(c);
    server = std::make_unique<server::Server>(c);
    port = server->start();
    thread = std::thread([this] { server->run(); });
    // Ready when it answers (Server::stop() is safe before that too: ServerStop in
    // behaviour_test), within 60 s however loaded the machine is.
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < until) {
      httplib::Client probe("127.0.0.1", port);
      probe.set_connection_timeout(1, 0);
      if (auto r = probe.Get("/healthz"); r && r->status == 200) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ~TestServer() {
    server->stop();
    thread.join();
  }
  server::Context& ctx() { return server->context(); }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(120, 0);
    return c;
  }
};

// A TCP connection to the server on loopback with `request` sent as is; -1 if it cannot connect.
inline int connect_and_send(int port, const std::string& request) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  std::size_t sent = 0;
  while (sent < request.size()) {
    const auto n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  return fd;
}

// Sends `request` as is and returns the server's first response (or what came in 60 s).
inline std::string raw_http(int port, const std::string& request) {
  const int fd = connect_and_send(port, request);
  if (fd < 0) return "";
  std::string out;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < until) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 200) <= 0) continue;
    char buf[4096];
    const auto n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    out.append(buf, static_cast<std::size_t>(n));
    // Done once the headers and Content-Length bytes of body are in.
    const auto end = out.find("\r\n\r\n");
    const auto cl = out.find("Content-Length: ");
    if (end != std::string::npos && cl != std::string::npos && cl < end &&
        out.size() >= end + 4 + std::stoul(out.substr(cl + 16))) {
      break;
    }
  }
  ::close(fd);
  return out;
}

// Sends `request` and reads until the server closes the connection (or 60 s pass): the whole
// byte stream it answered, and whether it closed.
struct RawExchange {
  std::string bytes;
  bool closed = false;
};
inline RawExchange raw_until_close(int port, const std::string& request) {
  RawExchange out;
  const int fd = connect_and_send(port, request);
  if (fd < 0) return out;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < until) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char buf[4096];
    const auto n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) {
      out.closed = true;
      break;
    }
    out.bytes.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return out;
}

// The 2021 Bahrain race's fastest lap (FastF1 export) as CSV text.
inline std::string telemetry_2021() {
  std::ifstream in(fs::path(PITWALL_SHARED_DIR) / "telemetry" / "bahrain-2021-race-lap56.csv");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A car fit request on that lap: QSS refinement only (no lap NLP), quick enough for tests.
inline json car_fit_body() {
  return {{"track", "bahrain"},
          {"nlp", false},
          {"laps",
           {{{"name", "lap56"},
             {"telemetry_csv", telemetry_2021()},
             {"mass_kg", 760},
             {"battery_mj", -2},
             {"battery_init_mj", 4}}}}};
}

inline int status_of(const std::string& raw) {
  return raw.size() > 12 ? std::stoi(raw.substr(9, 3)) : -1;
}

inline json body_json(const httplib::Result& r) {
  return r ? json::parse(r->body, nullptr, false) : json();
}

// The first entry of a problem answer's errors[] (null when there is none).
inline json first_error(const httplib::Result& r) {
  const auto doc = body_json(r);
  return doc.is_object() && doc.contains("errors") && doc["errors"].is_array() &&
                 !doc["errors"].empty()
             ? doc["errors"][0]
             : json();
}

// Polls GET /v1/jobs/{id} until `done` says so or `seconds` pass; returns the last job.
template <class Done>
json wait_job(httplib::Client& c, const std::string& id, Done done, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  json job;
  while (std::chrono::steady_clock::now() < until) {
    job = body_json(c.Get(("/v1/jobs/" + id).c_str()));
    if (done(job)) return job;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return job;
}

// A grid of 24 nominal + 2 battery-limit points, all on the falling branch (enough for the
// fit's minimum of 20 nominal points), for map builds at a coarse step.
inline json tiny_grid() {
  return json::parse(R"({
    "name": "tiny",
    "nominal": {"fuel_mj": [70, 72, 74, 76, 78, 80], "battery_delta_mj": [-1, 0],
                "mass_kg": [760, 800]},
    "battery": {"fuel_mj": [76], "battery_delta_mj": [0], "mass_kg": [800],
                "battery_init_mj": [1, 2]}})");
}

}  // namespace pitwall::server_test
