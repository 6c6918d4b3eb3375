// WorkerPool against real child processes (/bin/sh scripts speaking the line protocol): tasks
// are all answered, a crashing or hanging worker fails only its own task and is replaced.
#include "api/worker_pool.hpp"

#include <gtest/gtest.h>

#include <map>
#include <set>

namespace pitwall::api {
namespace {

// A worker that answers each task line L with a partial line and then {"type":"result","echo":L}.
// Task "crash" makes it kill itself, "hang" makes it sleep, "junk" makes it write garbage.
const char* kScript = R"(
while IFS= read -r line; do
  case "$line" in
    *crash*) kill -SEGV $$ ;;
    *hang*) exec sleep 30 ;;
    *junk*) echo "not json" ;;
    *) echo "{\"type\":\"progress\"}"; echo "{\"type\":\"result\",\"echo\":$line}" ;;
  esac
done
)";

WorkerPoolOptions sh_workers(std::size_t n, std::chrono::milliseconds timeout) {
  WorkerPoolOptions o;
  o.argv = {"/bin/sh", "-c", kScript};
  o.workers = n;
  o.task_timeout = timeout;
  return o;
}

struct Outcome {
  std::map<std::size_t, int> partial;
  std::map<std::size_t, std::string> final;
  std::map<std::size_t, std::string> failed;
};

Outcome run(WorkerPool& pool, const std::vector<std::string>& tasks) {
  Outcome o;
  pool.run(
      tasks,
      [&](const WorkerLine& l) {
        if (l.final) {
          EXPECT_EQ(o.final.count(l.task), 0u) << "task ended twice";
          o.final[l.task] = l.json;
        } else {
          ++o.partial[l.task];
        }
      },
      [&](const WorkerFailure& f) { o.failed[f.task] = f.reason; });
  return o;
}

TEST(WorkerPool, EveryTaskIsAnsweredOnceWithItsOwnResult) {
  WorkerPool pool(sh_workers(3, std::chrono::seconds(10)));
  std::vector<std::string> tasks;
  for (int i = 0; i < 20; ++i) tasks.push_back(std::to_string(i));
  const auto o = run(pool, tasks);
  ASSERT_EQ(o.final.size(), tasks.size());
  EXPECT_TRUE(o.failed.empty());
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    EXPECT_EQ(o.final.at(i), "{\"type\":\"result\",\"echo\":" + tasks[i] + "}");
    EXPECT_EQ(o.partial.at(i), 1);
  }
}

TEST(WorkerPool, CrashFailsOnlyThatTaskAndTheWorkerIsReplaced) {
  WorkerPool pool(sh_workers(2, std::chrono::seconds(10)));
  const auto o = run(pool, {"1", "\"crash\"", "2", "3", "\"crash\"", "4"});
  EXPECT_EQ(o.final.size(), 4u);
  ASSERT_EQ(o.failed.size(), 2u);
  EXPECT_NE(o.failed.at(1).find("signal 11"), std::string::npos) << o.failed.at(1);
  EXPECT_EQ(o.final.count(5), 1u);
  // The pool still has both workers for the next run.
  const auto again = run(pool, {"5", "6"});
  EXPECT_EQ(again.final.size(), 2u);
}

// Only tasks that never answer meet the short limit: a task that answers could still miss it
// on a loaded machine. The second hang runs on the worker that replaced the first one's, so it
// timing out too shows the pool goes on after a kill.
TEST(WorkerPool, HangingTaskTimesOutWithAReason) {
  WorkerPool pool(sh_workers(1, std::chrono::milliseconds(300)));
  const auto o = run(pool, {"\"hang\"", "\"hang\""});
  EXPECT_TRUE(o.final.empty());
  ASSERT_EQ(o.failed.size(), 2u);
  for (const auto& [task, reason] : o.failed)
    EXPECT_NE(reason.find("timed out"), std::string::npos) << task << ": " << reason;
  EXPECT_EQ(pool.size(), 1u);
}

TEST(WorkerPool, ProtocolViolationIsAFailureNotAResult) {
  WorkerPool pool(sh_workers(1, std::chrono::seconds(10)));
  const auto o = run(pool, {"\"junk\"", "8"});
  ASSERT_EQ(o.failed.count(0), 1u);
  EXPECT_NE(o.failed.at(0).find("not a protocol message"), std::string::npos);
  EXPECT_EQ(o.final.count(1), 1u);
}

TEST(WorkerPool, CancelStopsRunningTasks) {
  WorkerPool pool(sh_workers(2, std::chrono::seconds(30)));
  int polls = 0;
  std::set<std::size_t> ended;
  pool.run(
      {"\"hang\"", "\"hang\"", "1"}, [&](const WorkerLine& l) { ended.insert(l.task); },
      [&](const WorkerFailure& f) { ended.insert(f.task); }, [&] { return ++polls > 5; });
  EXPECT_TRUE(ended.empty());
  EXPECT_EQ(pool.size(), 2u);
}

}  // namespace
}  // namespace pitwall::api
