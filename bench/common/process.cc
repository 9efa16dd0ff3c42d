#include "bench/common/process.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <ctime>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

extern char** environ;

namespace modalbench {

void become_child(pid_t parent, bool own_group, int exit_code) {
  if (own_group) ::setpgid(0, 0);
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  // The parent may have died before the line above took effect.
  if (::getppid() != parent) ::_exit(exit_code);
  struct sigaction deflt {};
  deflt.sa_handler = SIG_DFL;
  ::sigaction(SIGINT, &deflt, nullptr);
  ::sigaction(SIGTERM, &deflt, nullptr);
  sigset_t none;  // the pools block SIGCHLD to wait for their children
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
}

namespace {

std::atomic<int> g_signal{0};
extern "C" void record_signal(int signal) { g_signal = signal; }

// The message of a start that failed: `what` and the errno of the step.
std::runtime_error start_error(const std::string& what, int error) {
  return std::runtime_error(fmt::format("cannot start {}: {}", what, std::strerror(error)));
}

// In the forked child, before exec: only async-signal-safe calls. Reports
// the errno of a step that fails on `report` and exits.
[[noreturn]] void exec_child(const char* program, char* const* argv, const char* dir, int log,
                             int null_in, int null_out, bool own_group, pid_t parent, int report) {
  become_child(parent, own_group, 127);
  struct sigaction deflt {};
  deflt.sa_handler = SIG_DFL;
  ::sigaction(SIGPIPE, &deflt, nullptr);  // the program's own, not ours
  int error = 0;
  if (::dup2(null_in, STDIN_FILENO) < 0 || ::dup2(null_out, STDOUT_FILENO) < 0 ||
      ::dup2(log, STDERR_FILENO) < 0 || (dir != nullptr && ::chdir(dir) != 0)) {
    error = errno;
  } else {
    ::execve(program, argv, environ);
    error = errno;
  }
  while (::write(report, &error, sizeof error) < 0 && errno == EINTR) {
  }
  ::_exit(127);
}

}  // namespace

pid_t spawn_logged(const std::string& program, std::vector<std::string> args,
                   const std::string& log, const SpawnOptions& options, const std::string& what) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // Everything the child needs is made here: between fork and exec only
  // async-signal-safe calls are allowed.
  const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) throw start_error(what, errno);
  const int null_in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const int null_out = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  int report[2] = {-1, -1};
  const bool ready = null_in >= 0 && null_out >= 0 && ::pipe2(report, O_CLOEXEC) == 0;
  const int setup_error = errno;
  auto close_all = [&] {
    for (const int fd : {log_fd, null_in, null_out, report[0], report[1]}) {
      if (fd >= 0) ::close(fd);
    }
  };
  if (!ready) {
    close_all();
    throw start_error(what, setup_error);
  }
  const char* dir = options.working_dir.empty() ? nullptr : options.working_dir.c_str();
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int error = errno;
    close_all();
    throw start_error(what, error);
  }
  if (pid == 0) {
    exec_child(program.c_str(), argv.data(), dir, log_fd, null_in, null_out, options.own_group,
               parent, report[1]);
  }
  // Also here, so that the group exists before the child runs.
  if (options.own_group) ::setpgid(pid, pid);
  ::close(report[1]);
  report[1] = -1;
  // The pipe closes at the exec (close-on-exec) or holds the errno of the
  // step that failed.
  int error = 0;
  ssize_t n = 0;
  while ((n = ::read(report[0], &error, sizeof error)) < 0 && errno == EINTR) {
  }
  close_all();
  if (n == static_cast<ssize_t>(sizeof error)) {
    ::waitpid(pid, nullptr, 0);
    throw start_error(what, error);
  }
  return pid;
}

namespace {
std::string signal_name(int signal) {
  const char* abbrev = sigabbrev_np(signal);
  return abbrev != nullptr ? fmt::format("SIG{}", abbrev) : fmt::format("signal {}", signal);
}
}  // namespace

Interrupted::Interrupted(int signal)
    : std::runtime_error(fmt::format("interrupted by {}", signal_name(signal))), signal_(signal) {}

namespace {
struct sigaction g_old_int {
}, g_old_term{};
int g_guards = 0;
}  // namespace

InterruptGuard::InterruptGuard() {
  if (g_guards++ > 0) return;
  g_signal = 0;
  struct sigaction action {};
  action.sa_handler = record_signal;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, &g_old_int);
  ::sigaction(SIGTERM, &action, &g_old_term);
}

InterruptGuard::~InterruptGuard() {
  if (--g_guards > 0) return;
  ::sigaction(SIGINT, &g_old_int, nullptr);
  ::sigaction(SIGTERM, &g_old_term, nullptr);
}

void InterruptGuard::check() {
  if (const int signal = g_signal.load(); signal != 0) throw Interrupted(signal);
}

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void kill_children(const std::vector<Child>& children) {
  for (const Child& c : children) {
    ::kill(-c.pid, SIGKILL);  // its process group, when it leads one
    ::kill(c.pid, SIGKILL);
  }
  for (const Child& c : children) {
    while (::waitpid(c.pid, nullptr, 0) < 0 && errno == EINTR) {
    }
  }
}

ChildEnd wait_any(const std::vector<Child>& children, double timeout) {
  for (;;) {
    for (std::size_t i = 0; i < children.size(); ++i) {
      siginfo_t info{};
      if (::waitid(P_PID, static_cast<id_t>(children[i].pid), &info, WEXITED | WNOHANG | WNOWAIT) !=
              0 ||
          info.si_pid != children[i].pid) {
        continue;
      }
      // What it left in its process group goes with it, killed before it is
      // reaped so that the group's number cannot yet be another's.
      ::kill(-children[i].pid, SIGKILL);
      int status = 0;
      ::waitpid(children[i].pid, &status, 0);
      if (WIFSIGNALED(status)) return {i, ChildEnd::Kind::kSignaled, WTERMSIG(status)};
      return {i, ChildEnd::Kind::kExited, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
    }
    if (g_signal.load() != 0) {
      kill_children(children);
      InterruptGuard::check();
    }
    const double now = steady_seconds();
    for (std::size_t i = 0; i < children.size(); ++i) {
      if (timeout > 0.0 && now - children[i].start > timeout) {
        kill_children(children);
        return {i, ChildEnd::Kind::kTimedOut, 0};
      }
    }
    const timespec pause = {0, 10'000'000};  // a signal cuts it short
    ::nanosleep(&pause, nullptr);
  }
}

std::string utc_now(const char* format) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  // strftime returns 0, the buffer unterminated, when the text does not fit.
  std::string text(64, '\0');
  std::size_t size = 0;
  while ((size = std::strftime(text.data(), text.size(), format, &tm)) == 0 && text.size() < 4096) {
    text.resize(2 * text.size());
  }
  text.resize(size);
  return text;
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.starts_with("model name")) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  }
  return "unknown";
}

}  // namespace modalbench
