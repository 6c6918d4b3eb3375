// Durability: `pitwall serve` (the real binary, a child process) is SIGKILLed in the middle of
// a map build job; restarted on the same database it finds the job, resumes it from the
// points already stored without solving any of them again, finishes, and both database files
// pass PRAGMA integrity_check. SIGTERM then shuts it down cleanly. The child servers inherit
// the test's environment, without the shipped maps (checked).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <map>
#include <sstream>

#include "storage/map_build_store.hpp"
#include "storage/service_store.hpp"
#include "tests/server/server_support.hpp"

namespace pitwall::server_test {
namespace {

struct ServeProcess {
  pid_t pid = -1;
  int port = -1;
};

// Starts `pitwall serve --port 0` and reads the port it prints.
ServeProcess start_serve(const fs::path& dir) {
  const auto out = dir / ("serve-" + std::to_string(std::rand()) + ".out");
  ServeProcess p;
  p.pid = ::fork();
  if (p.pid == 0) {
    const auto db = (dir / "service.db").string();
    const auto log = (dir / "serve.log").string();
    std::freopen(out.c_str(), "w", stdout);
    std::freopen(log.c_str(), "a", stderr);
    ::execl(PITWALL_CLI_PATH, PITWALL_CLI_PATH, "serve", "--port", "0", "--db", db.c_str(),
            "--workers", "1", "--queue-limit", "4", static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 300 && p.port < 0; ++i) {
    std::ifstream in(out);
    std::string line;
    if (std::getline(in, line)) {
      const auto at = line.rfind(':');
      if (at != std::string::npos && line.find("listening") != std::string::npos) {
        p.port = std::stoi(line.substr(at + 1));
      }
    }
    if (p.port < 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return p;
}

TEST(ServiceCrash, SigkilledMapBuildResumesWithoutRecomputingStoredPoints) {
  // A fresh PITWALL_CACHE_DIR holding the synthetic map, and a PITWALL_DATA_DIR without the
  // shipped maps: set in this process before the fork, so the servers inherit them.
  const auto own_map = put_synthetic_map_in_cache();
  const auto dir = race_api_test::map_files().dir / "crash";
  fs::remove_all(dir);
  fs::create_directories(dir);

  auto first = start_serve(dir);
  ASSERT_GT(first.port, 0) << "pitwall serve did not start";
  httplib::Client c("127.0.0.1", first.port);
  c.set_read_timeout(60, 0);
  // The child server sees the test's map, not the shipped one of the same id.
  EXPECT_EQ(shipped_map_shadows_own(c, own_map), "");
  const json body = {{"track", "bahrain"}, {"grid", tiny_grid()}, {"step_m", 25}};
  auto r = c.Post("/v1/maps", body.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const auto answer = json::parse(r->body);
  const std::string job_id = answer["job"]["id"];
  const std::string map_id = answer["map_id"];

  // Kill it once a few points are stored.
  const auto mid = wait_job(
      c, job_id, [](const json& j) { return j.value("done", 0) >= 6; }, 60);
  ASSERT_GE(mid.value("done", 0), 6) << mid;
  ASSERT_EQ(mid["state"], "running");
  ::kill(first.pid, SIGKILL);
  int status = 0;
  ::waitpid(first.pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));

  const auto build_db = (dir / "service.db.files" / "builds" / (map_id.substr(0, 16) + ".db"));
  ASSERT_TRUE(fs::exists(build_db));
  std::map<std::int64_t, double> stored;  // index -> solve time: unchanged if never re-solved
  {
    storage::MapBuildStore store(build_db.string(), map_id, "");
    EXPECT_EQ(store.integrity_check(), "ok");
    for (const auto& p : store.points()) stored[p.index] = p.solve_time_s;
  }
  ASSERT_GE(stored.size(), 6u);
  {
    storage::ServiceStore svc((dir / "service.db").string());
    EXPECT_EQ(svc.integrity_check(), "ok");
    EXPECT_EQ(svc.find_job(job_id)->state, "running");  // as the killed server left it
  }

  auto second = start_serve(dir);
  ASSERT_GT(second.port, 0);
  httplib::Client c2("127.0.0.1", second.port);
  c2.set_read_timeout(60, 0);
  const auto done = wait_job(
      c2, job_id, [](const json& j) { return server::job_finished(j.value("state", "")); }, 120);
  EXPECT_EQ(done["state"], "succeeded") << done;
  EXPECT_EQ(done["result_url"], "/v1/maps/" + map_id);
  const auto map = json::parse(c2.Get(("/v1/maps/" + map_id).c_str())->body);
  EXPECT_EQ(map["status"], "ready") << map;
  const auto& build = map["result"]["build"];
  // The resumed run solved only what was not stored.
  EXPECT_GE(build["points_stored_before"].get<std::size_t>() +
                build["points_inadmissible"].get<std::size_t>(),
            stored.size())
      << build;
  EXPECT_EQ(build["points_stored_before"].get<std::size_t>() +
                build["points_inadmissible"].get<std::size_t>() +
                build["points_solved"].get<std::size_t>(),
            build["points_total"].get<std::size_t>())
      << build;
  // The kill came before the last point: the resumed run had work left, and did it.
  EXPECT_LT(stored.size(), build["points_total"].get<std::size_t>()) << build;
  EXPECT_GE(build["points_solved"].get<std::size_t>(), 1u) << build;
  EXPECT_TRUE(build["complete"].get<bool>());
  EXPECT_TRUE(map["result"]["map"]["metrics"].is_object()) << map;
  // Evaluating the fitted map: more fuel is faster on the falling branch.
  const json eval = {
      {"points",
       {{{"fuel_mj", 72}, {"battery_mj", 0}, {"mass_kg", 780}, {"battery_init_mj", 2}},
        {{"fuel_mj", 78}, {"battery_mj", 0}, {"mass_kg", 780}, {"battery_init_mj", 2}}}}};
  const auto ev =
      c2.Post(("/v1/maps/" + map_id + "/eval").c_str(), eval.dump(), "application/json");
  ASSERT_EQ(ev->status, 200) << ev->body;
  const auto pts = json::parse(ev->body)["points"];
  EXPECT_GT(pts[0]["lap_time_s"].get<double>(), pts[1]["lap_time_s"].get<double>());
  // The same request again: the map exists, answered at once.
  r = c2.Post("/v1/maps", body.dump(), "application/json");
  EXPECT_EQ(r->status, 200) << r->body;

  ::kill(second.pid, SIGTERM);
  ::waitpid(second.pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;

  storage::MapBuildStore store(build_db.string(), map_id, "");
  EXPECT_EQ(store.integrity_check(), "ok");
  std::size_t kept = 0;
  for (const auto& p : store.points()) {
    if (stored.count(p.index)) {
      EXPECT_EQ(p.solve_time_s, stored[p.index]) << p.index;
      ++kept;
    }
  }
  EXPECT_EQ(kept, stored.size());  // no point stored before the kill was lost
  storage::ServiceStore svc((dir / "service.db").string());
  EXPECT_EQ(svc.integrity_check(), "ok");
}

}  // namespace
}  // namespace pitwall::server_test
