#include "api/worker_pool.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace pitwall::api {
namespace {

std::string describe_exit(int status) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return "worker killed by signal " + std::to_string(sig) + " (" + strsignal(sig) + ")";
  }
  if (WIFEXITED(status)) return "worker exited with code " + std::to_string(WEXITSTATUS(status));
  return "worker ended";
}

// A final line ends a task: {"type": "result" | "error", ...}.
bool is_final_line(const std::string& line, bool& valid) {
  const auto doc = nlohmann::json::parse(line, nullptr, false);
  valid = doc.is_object() && doc.contains("type") && doc["type"].is_string();
  if (!valid) return false;
  const auto type = doc["type"].get<std::string>();
  return type == "result" || type == "error";
}

}  // namespace

WorkerPool::WorkerPool(WorkerPoolOptions options) : options_(std::move(options)) {
  if (options_.argv.empty()) throw std::invalid_argument("WorkerPool: empty worker command");
  if (options_.workers == 0) throw std::invalid_argument("WorkerPool: zero workers");
  // A worker that dies while we write its task must not kill us: the write then fails with
  // EPIPE and the death is reported through waitpid like any other.
  ::signal(SIGPIPE, SIG_IGN);
  workers_.resize(options_.workers);
  for (auto& w : workers_) start(w);
}

WorkerPool::~WorkerPool() {
  for (auto& w : workers_) stop(w, false);
}

void WorkerPool::start(Worker& w) {
  int in[2], out[2];
  if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0) {
    throw std::runtime_error(std::string("WorkerPool: pipe failed: ") + std::strerror(errno));
  }
  std::vector<char*> argv;
  for (auto& a : options_.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0)
    throw std::runtime_error(std::string("WorkerPool: fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    // Child: stdin from the pool, stdout to the pool, stderr shared (worker logs).
    if (options_.own_process_group) ::setpgid(0, 0);
    ::dup2(in[0], STDIN_FILENO);
    ::dup2(out[1], STDOUT_FILENO);
    ::execv(argv[0], argv.data());
    _exit(127);
  }
  // Also from the parent, so that a kill right after fork already finds the group (the call
  // fails harmlessly once the child has exec'd, by then it has made the group itself).
  if (options_.own_process_group) ::setpgid(pid, pid);
  ::close(in[0]);
  ::close(out[1]);
  w = Worker{};
  w.pid = pid;
  w.to_child = in[1];
  w.from_child = out[0];
}

void WorkerPool::kill_worker(const Worker& w) const {
  if (w.pid <= 0) return;
  // The group's id is the worker's pid; it stays reserved while the worker is alive or an
  // unreaped zombie, so this is only ever called before waitpid reaps it.
  if (options_.own_process_group) ::kill(-w.pid, SIGKILL);
  ::kill(w.pid, SIGKILL);
}

void WorkerPool::stop(Worker& w, bool kill_now) {
  if (w.to_child >= 0) ::close(w.to_child);  // EOF: a worker exits when its stdin closes
  if (w.pid > 0) {
    if (kill_now) kill_worker(w);
    // Give an idle worker a moment to exit on EOF (without reaping it: WNOWAIT), then make
    // sure, of it and of anything it left in its group.
    siginfo_t info{};
    for (int i = 0; i < 50; ++i) {
      info.si_pid = 0;
      if (::waitid(P_PID, static_cast<id_t>(w.pid), &info, WEXITED | WNOHANG | WNOWAIT) != 0 ||
          info.si_pid != 0) {
        break;
      }
      ::usleep(10'000);
    }
    kill_worker(w);
    int status = 0;
    ::waitpid(w.pid, &status, 0);
  }
  if (w.from_child >= 0) ::close(w.from_child);
  w = Worker{};
}

bool WorkerPool::send(Worker& w, const std::string& line) {
  std::string data = line + "\n";
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(w.to_child, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

void WorkerPool::run(const std::vector<std::string>& tasks,
                     const std::function<void(const WorkerLine&)>& on_line,
                     const std::function<void(const WorkerFailure&)>& on_failure,
                     const std::function<bool()>& cancelled) {
  std::size_t next = 0, ended = 0;
  // Ends worker w's task with a failure and replaces the worker.
  auto fail = [&](Worker& w, const std::string& reason) {
    const auto task = static_cast<std::size_t>(w.task);
    stop(w, true);
    start(w);
    ++ended;
    on_failure(WorkerFailure{task, reason});
  };
  while (ended < tasks.size()) {
    if (cancelled()) {
      for (auto& w : workers_) {
        if (w.task >= 0) {
          stop(w, true);
          start(w);
        }
      }
      return;
    }
    for (auto& w : workers_) {
      if (w.task >= 0 || next >= tasks.size()) continue;
      w.task = static_cast<long>(next++);
      w.started = std::chrono::steady_clock::now();
      if (!send(w, tasks[static_cast<std::size_t>(w.task)])) {
        int status = 0;
        kill_worker(w);  // with whatever it started
        ::waitpid(w.pid, &status, 0);
        w.pid = -1;  // already reaped
        fail(w, describe_exit(status) + " before reading its task");
      }
    }
    std::vector<pollfd> fds;
    std::vector<Worker*> polled;
    for (auto& w : workers_) {
      if (w.task < 0) continue;
      fds.push_back(pollfd{w.from_child, POLLIN, 0});
      polled.push_back(&w);
    }
    if (fds.empty()) continue;
    // Wake at least every 100 ms to check cancellation and time limits.
    const int ready = ::poll(fds.data(), fds.size(), 100);
    if (ready < 0 && errno != EINTR) {
      throw std::runtime_error(std::string("WorkerPool: poll failed: ") + std::strerror(errno));
    }
    const auto now = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < fds.size(); ++i) {
      Worker& w = *polled[i];
      if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) {
        char chunk[65536];
        const ssize_t n = ::read(w.from_child, chunk, sizeof chunk);
        if (n <= 0) {
          int status = 0;
          // Its stdout closed: it has ended or is ending. Whatever it started goes with it
          // (a SIGKILL to a zombie does not change its exit status).
          kill_worker(w);
          ::waitpid(w.pid, &status, 0);
          const auto reason = describe_exit(status);
          w.pid = -1;
          fail(w, reason);
          continue;
        }
        w.buffer.append(chunk, static_cast<std::size_t>(n));
        std::size_t eol;
        while (w.task >= 0 && (eol = w.buffer.find('\n')) != std::string::npos) {
          std::string line = w.buffer.substr(0, eol);
          w.buffer.erase(0, eol + 1);
          bool valid = false;
          const bool final = is_final_line(line, valid);
          if (!valid) {
            fail(w, "worker wrote a line that is not a protocol message: " + line.substr(0, 200));
            break;
          }
          const auto task = static_cast<std::size_t>(w.task);
          if (final) {
            w.task = -1;
            ++ended;
          }
          on_line(WorkerLine{task, std::move(line), final});
        }
        if (w.task < 0) continue;
      }
      if (w.task >= 0 && now - w.started > options_.task_timeout) {
        const auto s =
            std::chrono::duration_cast<std::chrono::seconds>(options_.task_timeout).count();
        fail(w, "timed out after " + std::to_string(s) + " s (wall clock)");
      }
    }
  }
}

}  // namespace pitwall::api
