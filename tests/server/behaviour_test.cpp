// How the service behaves at its edges: a QSS lap needs no time limit, an MPC measurement
// cannot redefine the race, solver processes of a cancelled job (and of a stopped server) do not
// outlive it, the server's connections have TCP_NODELAY and its listen backlog is long, results
// show no server file paths, a POST without a length has an empty body, built-in and stored
// catalog objects share one envelope, and the dashboard comes from its default folder.
#include <gtest/gtest.h>
#include <netinet/tcp.h>
#include <signal.h>
#include <sys/wait.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <set>
#include <vector>

// First: it includes Eigen before httplib.h (see there).
#include "tests/server/server_support.hpp"

#include "api/data_dir.hpp"
#include "api/worker_pool.hpp"
#include "server/static_files.hpp"

namespace pitwall::server_test {
namespace {

// ---- Processes: the `pitwall worker` processes below `root`, with their depth (1 = child).
std::map<pid_t, int> worker_descendants(pid_t root) {
  std::map<pid_t, pid_t> parent;
  std::map<pid_t, std::string> cmd;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const auto name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    const auto close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (state == 'Z') continue;
    const auto pid = static_cast<pid_t>(std::stol(name));
    parent[pid] = ppid;
    std::ifstream in(e.path() / "cmdline");
    std::string args((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    cmd[pid] = args;
  }
  std::map<pid_t, int> out;
  for (const auto& [pid, ppid] : parent) {
    int depth = 1;
    for (pid_t p = ppid; p > 1 && depth < 10; p = parent.count(p) ? parent[p] : 0, ++depth) {
      if (p == root) {
        if (cmd[pid].find("worker") != std::string::npos) out[pid] = depth;
        break;
      }
    }
  }
  return out;
}

bool alive_worker(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return false;
  const auto close = line.rfind(')');
  return close != std::string::npos && line.size() > close + 2 && line[close + 2] != 'Z';
}

// Waits until the workers below `root` have started workers of their own; returns them all.
std::map<pid_t, int> wait_for_grandchildren(pid_t root, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  std::map<pid_t, int> seen;
  while (std::chrono::steady_clock::now() < until) {
    const auto now = worker_descendants(root);
    seen.insert(now.begin(), now.end());
    for (const auto& [pid, depth] : now) {
      if (depth >= 2) return seen;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return seen;
}

std::vector<pid_t> still_alive(const std::map<pid_t, int>& pids, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  std::vector<pid_t> left;
  do {
    left.clear();
    for (const auto& [pid, depth] : pids) {
      if (depth >= 2 && alive_worker(pid)) left.push_back(pid);
    }
    if (left.empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  } while (std::chrono::steady_clock::now() < until);
  return left;
}

const json kPostEvaluatedPlan = {
    {"track", "bahrain"}, {"laps", 3}, {"fuel_kg", 6.0}, {"post_evaluate", true}};

class ServerBehaviour : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // The dashboard folder comes from default_dashboard_dir(): here a folder of the test's.
    const auto& files = race_api_test::map_files();
    dashboard_ = files.dir / "behaviour-dashboard";
    fs::create_directories(dashboard_);
    std::ofstream(dashboard_ / "index.html")
        << "<!doctype html><title>behaviour-dashboard</title>\n";
    ::setenv("PITWALL_DASHBOARD_DIR", dashboard_.c_str(), 1);
    server_ = new TestServer("behaviour");
    ::unsetenv("PITWALL_DASHBOARD_DIR");
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  static TestServer& srv() { return *server_; }
  static httplib::Result post(const std::string& path, const json& body) {
    auto c = srv().client();
    return c.Post(path.c_str(), body.dump(), "application/json");
  }
  static std::vector<std::string> error_paths(const httplib::Result& r) {
    std::vector<std::string> out;
    for (const auto& e : body_json(r).value("errors", json::array())) out.push_back(e["path"]);
    return out;
  }
  static TestServer* server_;
  static fs::path dashboard_;
};
TestServer* ServerBehaviour::server_ = nullptr;
fs::path ServerBehaviour::dashboard_;

// The default time limit is the NLP's: a QSS lap takes none and is solved.
TEST_F(ServerBehaviour, AQssLapNeedsNoTimeLimit) {
  auto r = post("/v1/laps", {{"track", "bahrain"}, {"method", "qss"}, {"step_m", 10.0}});
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 201) << r->body;
  const auto doc = body_json(r);
  EXPECT_FALSE(doc["request"].contains("time_limit_s")) << doc["request"];
  // Full power, unlimited energy: a Bahrain lap of the 2021 car is well under 100 s.
  const double t = doc["result"]["lap_time_s"];
  EXPECT_GT(t, 80.0);
  EXPECT_LT(t, 100.0);
  // A limit given with qss is refused as the CLI refuses it, naming the field.
  r = post("/v1/laps",
           {{"track", "bahrain"}, {"method", "qss"}, {"step_m", 10.0}, {"time_limit_s", 5}});
  ASSERT_EQ(r->status, 400) << r->body;
  const auto paths = error_paths(r);
  EXPECT_NE(std::find(paths.begin(), paths.end(), "/time_limit_s"), paths.end()) << r->body;
}

// A lap measurement is {lap, fuel_mj, battery_mj, events}; errors name the client's fields.
TEST_F(ServerBehaviour, AnMpcMeasurementCannotRedefineTheRace) {
  auto r = post("/v1/mpc/sessions", {{"track", "bahrain"}, {"laps", 20}, {"fuel_kg", 40.0}});
  ASSERT_EQ(r->status, 201) << r->body;
  const std::string laps_url =
      "/v1/mpc/sessions/" + body_json(r)["id"].get<std::string>() + "/laps";
  const double fuel_mj = 40.0 * 43.44 / 20.0;
  r = post(
      laps_url,
      {{"lap", 2}, {"fuel_mj", fuel_mj}, {"battery_mj", 4.0}, {"laps", 10}, {"fuel_kg", 20.0}});
  ASSERT_EQ(r->status, 400) << r->body;
  auto paths = error_paths(r);
  EXPECT_NE(std::find(paths.begin(), paths.end(), "/laps"), paths.end()) << r->body;
  EXPECT_NE(std::find(paths.begin(), paths.end(), "/fuel_kg"), paths.end()) << r->body;
  // The measured fuel is fuel_mj to the client, whatever the use case calls it.
  for (const json& bad : {json{{"lap", 2}, {"battery_mj", 4.0}},
                          json{{"lap", 2}, {"fuel_mj", -1.0}, {"battery_mj", 4.0}}}) {
    r = post(laps_url, bad);
    ASSERT_EQ(r->status, 400) << r->body;
    paths = error_paths(r);
    EXPECT_EQ(paths, std::vector<std::string>{"/fuel_mj"}) << r->body;
    EXPECT_EQ(r->body.find("fuel_used"), std::string::npos) << r->body;
  }
  EXPECT_EQ(body_json(srv().client().Get(laps_url.c_str()))["items"].size(), 0u);
  // A good one is answered (the definition's 20 laps stand: 19 left after lap 2).
  r = post(laps_url, {{"lap", 2}, {"fuel_mj", fuel_mj}, {"battery_mj", 4.0}});
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(body_json(r)["plan"]["laps"].size(), 19u);
}

// Cancelling a job whose worker started workers of its own ends all of them.
TEST_F(ServerBehaviour, ACancelledPostEvaluationLeavesNoSolverProcess) {
  auto r = post("/v1/plans", kPostEvaluatedPlan);
  ASSERT_EQ(r->status, 202) << r->body;
  const std::string job = body_json(r)["job"]["id"];
  const auto seen = wait_for_grandchildren(::getpid(), 60);
  bool grandchildren = false;
  for (const auto& [pid, depth] : seen) grandchildren = grandchildren || depth >= 2;
  ASSERT_TRUE(grandchildren) << "the post-evaluation never started its workers";
  auto c = srv().client();
  const auto cancel = c.Post(("/v1/jobs/" + job + "/cancel").c_str(), "", "application/json");
  ASSERT_TRUE(cancel);
  EXPECT_EQ(cancel->status, 202) << cancel->body;
  const auto done = wait_job(
      c, job, [](const json& j) { return server::job_finished(j.value("state", "")); }, 30);
  EXPECT_EQ(done["state"], "cancelled") << done;
  EXPECT_EQ(still_alive(seen, 60), std::vector<pid_t>{}) << "orphaned `pitwall worker` processes";
}

// SIGTERM to `pitwall serve` (the real binary) in the middle of a post-evaluation leaves no
// solver process either.
TEST(ServeProcess, SigtermLeavesNoSolverProcess) {
  // The map the plan is looked up by (as TestServer puts it; this test runs without one).
  const auto maps = race_api_test::map_files().dir / "cache" / "maps";
  fs::create_directories(maps);
  race_api_test::write_map(maps, "bahrain-nominal-by-inputs",
                           race_api_test::provenance("bahrain", "f1-2021", "nominal"));
  const auto dir = race_api_test::map_files().dir / "behaviour-sigterm";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto out = dir / "serve.out";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const auto db = (dir / "service.db").string();
    std::freopen(out.c_str(), "w", stdout);
    std::freopen((dir / "serve.log").c_str(), "w", stderr);
    ::execl(PITWALL_CLI_PATH, PITWALL_CLI_PATH, "serve", "--port", "0", "--db", db.c_str(),
            "--workers", "2", "--queue-limit", "4", static_cast<char*>(nullptr));
    _exit(127);
  }
  int port = -1;
  for (int i = 0; i < 300 && port < 0; ++i) {
    std::ifstream in(out);
    std::string line;
    if (std::getline(in, line) && line.find("listening") != std::string::npos) {
      port = std::stoi(line.substr(line.rfind(':') + 1));
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  ASSERT_GT(port, 0) << "pitwall serve did not start";
  httplib::Client c("127.0.0.1", port);
  c.set_read_timeout(60, 0);
  const auto r = c.Post("/v1/plans", kPostEvaluatedPlan.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const auto seen = wait_for_grandchildren(pid, 60);
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  bool grandchildren = false;
  for (const auto& [p, depth] : seen) grandchildren = grandchildren || depth >= 2;
  ASSERT_TRUE(grandchildren) << "the post-evaluation never started its workers";
  EXPECT_EQ(still_alive(seen, 60), std::vector<pid_t>{}) << "orphaned `pitwall worker` processes";
}

// A stop() that comes before run() has entered httplib's listen loop is not lost: run()
// returns, rather than block in accept() for good (a SIGTERM right after start, or a test
// server stopped without a request). Each order is tried; a run() that does not return within 20 s
// fails the test and ends the process, so that ctest reports it instead of hanging.
TEST(ServerStop, StopBeforeOrWhileRunEntersReturns) {
  const auto dir = race_api_test::map_files().dir / "behaviour-stop";
  for (int order = 0; order < 3; ++order) {
    for (int round = 0; round < 5; ++round) {
      server::Server srv(test_server_config(dir, 1));
      ASSERT_GT(srv.start(), 0);
      std::atomic<bool> returned{false};
      std::thread runner;
      if (order == 0) {  // stop first, then run
        srv.stop();
        runner = std::thread([&] {
          srv.run();
          returned = true;
        });
      } else {  // run on a thread, stop at once (1) or after a moment (2)
        runner = std::thread([&] {
          srv.run();
          returned = true;
        });
        if (order == 2) std::this_thread::sleep_for(std::chrono::milliseconds(round));
        srv.stop();
      }
      for (int i = 0; i < 2000 && !returned; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (!returned) {
        ADD_FAILURE() << "run() did not return after stop() (order " << order << ", round " << round
                      << ")";
        std::_Exit(1);
      }
      runner.join();
    }
  }
}

// The pool itself: a worker's own children die with it when it is killed.
TEST(WorkerPoolProcessGroup, KillingAWorkerKillsItsProcessGroup) {
  const auto marker = race_api_test::map_files().dir / "behaviour-grandchild.pid";
  fs::remove(marker);
  api::WorkerPoolOptions o;
  // The worker starts a child of its own, says so, and hangs.
  o.argv = {"/bin/sh", "-c",
            "read -r line; sleep 300 & echo $! > '" + marker.string() +
                "'; echo '{\"type\":\"progress\"}'; wait"};
  o.workers = 1;
  o.own_process_group = true;
  api::WorkerPool pool(o);
  bool started = false;
  pool.run(
      {"{}"}, [&](const api::WorkerLine&) { started = true; }, [](const api::WorkerFailure&) {},
      [&] { return started; });
  ASSERT_TRUE(started);
  std::ifstream in(marker);
  pid_t grandchild = 0;
  in >> grandchild;
  ASSERT_GT(grandchild, 0);
  bool gone = false;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!gone && std::chrono::steady_clock::now() < until) {
    gone = !alive_worker(grandchild);
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(gone) << "the worker's child " << grandchild << " outlived it";
  if (!gone) ::kill(grandchild, SIGKILL);
}

// This process's IPv4 TCP sockets on the in-process server's port: its listening socket, or the
// connections it accepted.
std::vector<int> server_sockets(int port, bool listening_ones) {
  std::vector<int> out;
  for (const auto& e : fs::directory_iterator("/proc/self/fd")) {
    const int s = std::atoi(e.path().filename().c_str());
    sockaddr_in local{};
    socklen_t len = sizeof local;
    int listening = 0;
    socklen_t ll = sizeof listening;
    if (::getsockname(s, reinterpret_cast<sockaddr*>(&local), &len) != 0 ||
        local.sin_family != AF_INET || ntohs(local.sin_port) != port ||
        ::getsockopt(s, SOL_SOCKET, SO_ACCEPTCONN, &listening, &ll) != 0 ||
        (listening != 0) != listening_ones) {
      continue;
    }
    out.push_back(s);
  }
  return out;
}

// Responses are not held back by Nagle's algorithm: the server's connections have
// TCP_NODELAY. (The server runs in this process, so its accepted socket is one of our fds.)
TEST_F(ServerBehaviour, ServerConnectionsHaveTcpNodelay) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(srv().port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const std::string req = "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  ASSERT_EQ(::send(fd, req.data(), req.size(), MSG_NOSIGNAL), static_cast<ssize_t>(req.size()));
  char buf[1024];
  ASSERT_GT(::recv(fd, buf, sizeof buf, 0), 0);  // answered; the connection stays open
  int accepted = 0, nodelay = 0;
  for (const int s : server_sockets(srv().port, false)) {
    ++accepted;
    int on = 0;
    socklen_t ol = sizeof on;
    if (::getsockopt(s, IPPROTO_TCP, TCP_NODELAY, &on, &ol) == 0 && on) ++nodelay;
  }
  ::close(fd);
  EXPECT_GE(accepted, 1);
  EXPECT_EQ(nodelay, accepted);
}

// A burst of new connections is not dropped at the door: the server's listening socket has
// a backlog far above httplib's 5 (Linux reports a listening socket's backlog limit as
// tcpi_sacked of TCP_INFO).
TEST_F(ServerBehaviour, TheServerListensWithALongBacklog) {
  int listening_sockets = 0;
  std::uint32_t backlog = 0;
  for (const int s : server_sockets(srv().port, true)) {
    ++listening_sockets;
    tcp_info info{};
    socklen_t il = sizeof info;
    ASSERT_EQ(::getsockopt(s, IPPROTO_TCP, TCP_INFO, &info, &il), 0);
    backlog = info.tcpi_sacked;
  }
  ASSERT_EQ(listening_sockets, 1);
  EXPECT_GE(backlog, 128u);
}

// Results over HTTP carry map ids and object ids, never the server's file paths.
TEST_F(ServerBehaviour, ResultsDoNotShowServerFilePaths) {
  auto r = post("/v1/plans", {{"track", "bahrain"}, {"laps", 20}, {"fuel_kg", 41.5}});
  ASSERT_EQ(r->status, 201) << r->body;
  const auto doc = body_json(r);
  const auto& maps = doc["result"]["maps"];
  ASSERT_TRUE(maps.contains("normal")) << r->body;
  EXPECT_TRUE(maps["normal"]["map_id"].is_string());
  EXPECT_FALSE(maps["normal"].contains("file")) << maps;
  const auto again =
      srv().client().Get(("/v1/plans/" + body_json(r)["id"].get<std::string>()).c_str());
  for (const auto& body : {r->body, again->body}) {
    for (const auto& root : {srv().dir, api::cache_dir(), api::data_dir()}) {
      EXPECT_EQ(body.find(fs::absolute(root).lexically_normal().string()), std::string::npos)
          << root;
    }
  }
}

TEST(PublicDocuments, NameObjectsNotFiles) {
  server::add_private_root("/srv/pitwall/db.files");
  const auto doc = server::public_document(json::parse(R"({
    "car": "/srv/pitwall/db.files/cars/0123abcd.json", "track": "bahrain",
    "maps": {"nominal": {"map_id": "9e26", "file": "/home/u/.cache/pitwall/maps/9e26.json",
                         "variant": "nominal"}},
    "build": {"map_id": "9e26", "database": "/srv/pitwall/db.files/builds/9e26.db"},
    "laps": [{"note": "/srv/pitwall/db.files/grids/77.json"}]})"));
  EXPECT_EQ(doc["car"], "0123abcd");
  EXPECT_EQ(doc["track"], "bahrain");
  EXPECT_EQ(doc["maps"]["nominal"], json::parse(R"({"map_id": "9e26", "variant": "nominal"})"));
  EXPECT_FALSE(doc["build"].contains("database"));
  EXPECT_EQ(doc["laps"][0]["note"], "77");
}

// A POST without Content-Length and Transfer-Encoding has an empty body (RFC 9112 §6.3).
TEST_F(ServerBehaviour, APostWithoutLengthHasAnEmptyBody) {
  auto r = post("/v1/maps", {{"track", "bahrain"}, {"grid", tiny_grid()}, {"step_m", 40}});
  ASSERT_EQ(r->status, 202) << r->body;
  const std::string job = body_json(r)["job"]["id"];
  auto raw =
      raw_http(srv().port, "POST /v1/jobs/" + job + "/cancel HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  EXPECT_EQ(status_of(raw), 202) << raw;
  // A use case that needs a body says the (empty) body is not JSON, at once.
  raw = raw_http(
      srv().port,
      "POST /v1/laps HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n\r\n");
  EXPECT_EQ(status_of(raw), 400) << raw;
  EXPECT_NE(raw.find("malformed-json"), std::string::npos) << raw;
  // Chunked bodies are still refused unread.
  raw = raw_http(srv().port,
                 "POST /v1/laps HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                 "Transfer-Encoding: chunked\r\n\r\n2\r\n{}\r\n0\r\n\r\n");
  EXPECT_EQ(status_of(raw), 411) << raw;
  auto c = srv().client();
  wait_job(
      c, job, [](const json& j) { return server::job_finished(j.value("state", "")); }, 30);
}

// Built-in and stored cars (and tracks) answer one envelope with one shape of result.
TEST_F(ServerBehaviour, BuiltinAndStoredCatalogObjectsShareTheirEnvelope) {
  auto keys = [](const json& o) {
    std::set<std::string> k;
    for (const auto& [key, v] : o.items()) k.insert(key);
    return k;
  };
  const auto builtin = body_json(srv().client().Get("/v1/cars/f1-2021"));
  ASSERT_EQ(builtin["builtin"], true) << builtin;
  auto car = builtin["result"]["document"];
  ASSERT_TRUE(car.contains("mass_car_kg")) << builtin;
  car["name"] = "behaviour-envelope";
  car["mass_car_kg"] = car["mass_car_kg"].get<double>() + 5.0;
  const auto stored = body_json(post("/v1/cars", car));
  EXPECT_EQ(stored["builtin"], false) << stored;
  EXPECT_EQ(keys(builtin), keys(stored));
  EXPECT_EQ(keys(builtin["result"]), keys(stored["result"]));
  EXPECT_EQ(builtin["result"]["source"], "built-in");
  EXPECT_EQ(stored["result"]["source"], "request");
  EXPECT_DOUBLE_EQ(stored["result"]["document"]["mass_car_kg"].get<double>(),
                   builtin["result"]["document"]["mass_car_kg"].get<double>() + 5.0);
  for (const auto& o : {builtin, stored}) {
    EXPECT_EQ(o["status"], "ready");
    EXPECT_TRUE(o["inputs_hash"].is_string());
    EXPECT_TRUE(o["created_at"].is_string());
  }
  const auto track = body_json(srv().client().Get("/v1/tracks/bahrain"));
  const auto rules = body_json(srv().client().Get("/v1/regulations/f1-2014-2021"));
  EXPECT_EQ(keys(track), keys(builtin));
  EXPECT_EQ(keys(rules), keys(builtin));
  EXPECT_EQ(keys(rules["result"]), keys(builtin["result"]));
  EXPECT_NEAR(track["result"]["summary"]["length_m"].get<double>(), 5355.4, 1.0);
}

// The dashboard is served from default_dashboard_dir() (the installed copy in the image).
TEST_F(ServerBehaviour, TheDashboardComesFromTheDefaultDashboardDir) {
  const auto r = srv().client().Get("/");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_NE(r->body.find("behaviour-dashboard"), std::string::npos) << r->body.substr(0, 200);
  ::setenv("PITWALL_DASHBOARD_DIR", "/nonexistent-dashboard", 1);
  EXPECT_EQ(server::default_dashboard_dir(), fs::path("/nonexistent-dashboard"));
  ::unsetenv("PITWALL_DASHBOARD_DIR");
}

}  // namespace
}  // namespace pitwall::server_test
