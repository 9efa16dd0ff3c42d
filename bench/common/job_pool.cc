#include "bench/common/job_pool.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <iostream>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

#include "bench/common/process.h"

namespace modalbench {

namespace {

std::atomic<int> g_interrupted{0};
extern "C" void on_interrupt(int signal) { g_interrupted = signal; }

struct Running {
  std::size_t index;
  int result_fd;
  std::string result;
  std::chrono::steady_clock::time_point start;
  bool timed_out = false;
};

// Reads what is there on a non-blocking pipe; true at its end.
bool drain(Running& r) {
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(r.result_fd, buffer, sizeof buffer);
    if (n > 0) {
      r.result.append(buffer, static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0) return true;
    if (errno == EINTR) continue;
    return errno != EAGAIN && errno != EWOULDBLOCK;
  }
}

// Forks job `index`: its stdout and stderr to its log, its result to a pipe.
pid_t spawn(const PoolJob& job, int& result_read) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    throw std::runtime_error(fmt::format("cannot start a job: pipe: {}", std::strerror(errno)));
  }
  const char* log_path = job.log.empty() ? "/dev/null" : job.log.c_str();
  const int log = ::open(log_path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::runtime_error(fmt::format("cannot write {}: {}", log_path, std::strerror(errno)));
  }
  // Nothing buffered is copied into the child, to be written twice.
  std::fflush(nullptr);
  std::cout.flush();
  std::cerr.flush();
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    ::close(log);
    throw std::runtime_error(fmt::format("cannot start a job: fork: {}", std::strerror(errno)));
  }
  if (pid == 0) {
    become_child(parent, true, 1);
    ::close(fds[0]);
    const int null = ::open("/dev/null", O_RDONLY);
    ::dup2(null, STDIN_FILENO);
    ::dup2(log, STDOUT_FILENO);
    ::dup2(log, STDERR_FILENO);
    int code = 1;
    try {
      code = job.body(fds[1]);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "modalbench: error: %s\n", e.what());
    }
    std::fflush(nullptr);
    std::cout.flush();
    std::cerr.flush();
    ::_exit(code);
  }
  ::close(fds[1]);
  ::close(log);
  ::setpgid(pid, pid);  // also here, so that it holds before the child runs
  ::fcntl(fds[0], F_SETFL, ::fcntl(fds[0], F_GETFL) | O_NONBLOCK);
  result_read = fds[0];
  return pid;
}

// Saved and restored signal state around a pool.
class Signals {
 public:
  explicit Signals(bool catch_interrupts) : catching_(catch_interrupts) {
    if (catching_) {
      struct sigaction action {};
      action.sa_handler = on_interrupt;
      sigemptyset(&action.sa_mask);
      sigaction(SIGINT, &action, &old_int_);
      sigaction(SIGTERM, &action, &old_term_);
    }
    // A child's end is waited for as a signal, so that the next job starts
    // at once; SIGINT and SIGTERM still interrupt the wait.
    sigemptyset(&chld_);
    sigaddset(&chld_, SIGCHLD);
    sigprocmask(SIG_BLOCK, &chld_, &old_mask_);
  }
  ~Signals() {
    sigprocmask(SIG_SETMASK, &old_mask_, nullptr);
    if (catching_) {
      sigaction(SIGINT, &old_int_, nullptr);
      sigaction(SIGTERM, &old_term_, nullptr);
    }
  }
  Signals(const Signals&) = delete;
  Signals& operator=(const Signals&) = delete;
  const sigset_t& chld() const { return chld_; }

 private:
  bool catching_;
  struct sigaction old_int_ {
  }, old_term_{};
  sigset_t chld_{}, old_mask_{};
};

void kill_all(std::map<pid_t, Running>& running) {
  for (const auto& [child, r] : running) ::kill(-child, SIGKILL);  // its process group
  for (auto& [child, r] : running) {
    ::waitpid(child, nullptr, 0);
    ::close(r.result_fd);
  }
  running.clear();
}

}  // namespace

PoolOutcome run_pool(std::size_t count, const std::function<PoolJob(std::size_t)>& make,
                     const std::function<void(std::size_t, const JobEnd&)>& done,
                     const PoolSettings& settings) {
  const Signals signals(settings.catch_interrupts);
  const std::size_t parallel = settings.parallel > 0 ? settings.parallel : 1;
  std::map<pid_t, Running> running;
  std::size_t next = 0;
  bool idle_work = true;
  try {
    while ((next < count || !running.empty()) && g_interrupted == 0) {
      while (running.size() < parallel && next < count && g_interrupted == 0) {
        const std::size_t index = next++;
        const PoolJob job = make(index);
        int fd = -1;
        const pid_t pid = spawn(job, fd);
        running[pid] = {index, fd, {}, std::chrono::steady_clock::now()};
      }
      for (auto& [child, r] : running) drain(r);
      siginfo_t ended{};
      const bool any = ::waitid(P_ALL, 0, &ended, WEXITED | WNOHANG | WNOWAIT) == 0;
      const pid_t pid = any ? ended.si_pid : 0;
      if (pid > 0) {
        const auto it = running.find(pid);
        // What the job left in its process group would hold the result pipe
        // open: it goes with the job, killed before the job is reaped so that
        // the group's number cannot yet be another's.
        if (it != running.end()) ::kill(-pid, SIGKILL);
        int status = 0;
        ::waitpid(pid, &status, 0);
        if (it == running.end()) continue;
        Running r = std::move(it->second);
        running.erase(it);
        // Every writer in its process group has gone: the rest of the pipe is
        // there to read.
        ::fcntl(r.result_fd, F_SETFL, ::fcntl(r.result_fd, F_GETFL) & ~O_NONBLOCK);
        drain(r);
        ::close(r.result_fd);
        JobEnd end;
        end.wall_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
        end.result = std::move(r.result);
        if (r.timed_out) {
          end.kind = JobEnd::Kind::kTimedOut;
        } else if (WIFSIGNALED(status)) {
          end.kind = JobEnd::Kind::kSignaled;
          end.signal = WTERMSIG(status);
        } else {
          end.kind = JobEnd::Kind::kExited;
          end.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        }
        done(r.index, end);
        continue;
      }
      const auto now = std::chrono::steady_clock::now();
      for (auto& [child, r] : running) {
        if (settings.timeout > 0.0 && !r.timed_out &&
            std::chrono::duration<double>(now - r.start).count() > settings.timeout) {
          r.timed_out = true;
          ::kill(-child, SIGKILL);  // its process group
        }
      }
      if (idle_work && settings.idle) {
        idle_work = settings.idle();
        continue;  // and look at the children before the next piece
      }
      const timespec wait = {0, 20'000'000};  // and look at the pipes and time limits again
      sigtimedwait(&signals.chld(), nullptr, &wait);
    }
  } catch (...) {
    kill_all(running);
    throw;
  }
  const int interrupted = g_interrupted.exchange(0);
  if (interrupted == 0) return {};
  // Stop the jobs still running; none of them is reported.
  const std::size_t unfinished = running.size() + (count - next);
  kill_all(running);
  return {interrupted, unfinished};
}

std::string describe(const JobEnd& end, double timeout) {
  switch (end.kind) {
    case JobEnd::Kind::kExited:
      return fmt::format("exit code {}", end.exit_code);
    case JobEnd::Kind::kSignaled:
      return fmt::format("killed by {}", strsignal(end.signal));
    case JobEnd::Kind::kTimedOut:
      return fmt::format("timed out after {} s", timeout);
  }
  return "";
}

}  // namespace modalbench
