#include "bench/sweep/jobs.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "bench/common/json.h"
#include "bench/common/run_files.h"
#include "core/error.h"
#include "engines/registry.h"
#include "engines/run.h"

namespace modalbench::sweep {

namespace fs = std::filesystem;

namespace {

std::string last_line(const fs::path& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

// ---- running the jobs ----------------------------------------------------

std::atomic<int> g_interrupted{0};
extern "C" void on_interrupt(int signal) { g_interrupted = signal; }

struct Running {
  Job job;
  std::chrono::steady_clock::time_point start;
  bool timed_out = false;
};

// The references of each scenario and dt, built by the sweep the first time
// one of its jobs starts and inherited by every job's process: built once,
// not once per variant.
class ReferenceCache {
 public:
  std::shared_ptr<const References> get(const Job& job) {
    for (const auto& r : cache_) {
      if (r->parameters == job.resolved.parameters && r->initial == job.resolved.initial_state() &&
          r->dt == job.dt && r->times.size() == static_cast<std::size_t>(job.steps) + 1) {
        return r;
      }
    }
    try {
      cache_.push_back(References::make(job.resolved, job.dt));
    } catch (const std::exception&) {
      return nullptr;  // the job itself reports why
    }
    return cache_.back();
  }

 private:
  std::vector<std::shared_ptr<const References>> cache_;
};

// What a job's process does: the run and its files, as `modalbench run
// --out` would write them, and the exit code that command would give.
int run_job(const Job& job, const Spec& spec, const fs::path& dir,
            std::shared_ptr<const References> references) {
  int code = 0;
  try {
    const EngineVariant ev = find_variant(job.engine);
    inject_test_fault(ev);
    RunSettings settings;
    settings.dt = job.dt;
    settings.options = job.options;
    settings.references = std::move(references);
    const RunResult r = run(ev, job.resolved, settings);
    // The engine's own chatter belongs to the job's log, whole.
    std::fputs(r.engine_output.c_str(), stderr);
    const std::int64_t every =
        spec.output_every > 0 ? spec.output_every
                              : std::max<std::int64_t>(1, job.steps / (spec.trajectory_rows - 1));
    write_run_files(r, metrics_json(r), dir.string(), every, spec.trajectory_digits);
  } catch (const InputError& e) {
    std::fprintf(stderr, "modalbench: %s\n", e.what());
    code = 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "modalbench: error: %s\n", e.what());
    code = 1;
  }
  std::fflush(nullptr);
  std::cout.flush();
  std::cerr.flush();
  return code;
}

// Starts a job in a child process forked from the sweep, which has every
// engine loaded and the references built: no program to load, nothing to
// compute again. stdout and stderr go to the job's log.txt. The child has
// its own process group (a Ctrl-C at the terminal reaches the sweep only,
// which stops the jobs itself and records none of them as crashed) and dies
// with the sweep.
pid_t spawn_job(const Job& job, const Spec& spec, const fs::path& out,
                std::shared_ptr<const References> references) {
  const fs::path dir = out / job.folder;
  fs::create_directories(dir);
  const int log = ::open((dir / "log.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log < 0) {
    throw std::runtime_error(
        fmt::format("cannot write {}: {}", (dir / "log.txt").string(), std::strerror(errno)));
  }
  // Nothing buffered is copied into the child, to be written twice.
  std::fflush(nullptr);
  std::cout.flush();
  std::cerr.flush();
  const pid_t sweep = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log);
    throw std::runtime_error(fmt::format("cannot start a job: fork: {}", std::strerror(errno)));
  }
  if (pid == 0) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != sweep) ::_exit(1);  // the sweep died before the line above
    struct sigaction deflt {};
    deflt.sa_handler = SIG_DFL;
    ::sigaction(SIGINT, &deflt, nullptr);
    ::sigaction(SIGTERM, &deflt, nullptr);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    const int null = ::open("/dev/null", O_RDONLY);
    ::dup2(null, STDIN_FILENO);
    ::dup2(log, STDOUT_FILENO);
    ::dup2(log, STDERR_FILENO);
    ::_exit(run_job(job, spec, dir, std::move(references)));
  }
  ::close(log);
  ::setpgid(pid, pid);  // also here, so that it holds before the child runs
  return pid;
}

// Records how a job ended in its status.json (written last: its presence
// marks the job done, for --resume).
Json finish_job(const Running& r, int status, const fs::path& out) {
  const fs::path dir = out / r.job.folder;
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
  Json s = {{"engine", r.job.engine}, {"scenario", r.job.scenario_name},
            {"dt", r.job.dt},         {"folder", r.job.folder},
            {"wall_seconds", wall},   {"exit_code", nullptr},
            {"signal", nullptr},      {"message", ""}};
  if (r.timed_out) {
    s["status"] = "timed_out";
    s["message"] = "stopped after the time limit";
  } else if (WIFSIGNALED(status)) {
    s["status"] = "crashed";
    s["signal"] = strsignal(WTERMSIG(status));
    s["message"] = last_line(dir / "log.txt");
  } else {
    const int code = WEXITSTATUS(status);
    s["exit_code"] = code;
    if (code == 0) {
      const auto metrics = read_json((dir / "metrics.json").string());
      s["status"] = metrics && metrics->value("diverged", false) ? "diverged" : "ok";
      if (!metrics) s["status"] = "failed";
    } else {
      s["status"] = code == 2 ? "refused" : "failed";
      s["message"] = last_line(dir / "log.txt");
    }
  }
  write_json((dir / "status.json").string(), s);
  return s;
}

// What the sweep shows while it runs: on a terminal one line rewritten in
// place; otherwise, or with --verbose, one line per job.
class Progress {
 public:
  Progress(std::size_t total, bool verbose)
      : total_(total), terminal_(::isatty(STDERR_FILENO) == 1), lines_(verbose || !terminal_) {}

  void job_done(const Json& status) {
    ++done_;
    const std::string s = status["status"].get<std::string>();
    if (s != "ok") ++failed_;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double left = elapsed / static_cast<double>(done_) * static_cast<double>(total_ - done_);
    if (lines_) {
      fmt::print(stderr, "{}sweep: [{}/{}] {} {} dt {}: {}{} ({:.2f} s)\n", terminal_ ? "\r" : "",
                 done_, total_, status["engine"].get<std::string>(),
                 status["scenario"].get<std::string>(), status["dt"].get<double>(), s,
                 status["message"].get<std::string>().empty()
                     ? ""
                     : ": " + status["message"].get<std::string>(),
                 status["wall_seconds"].get<double>());
    } else {
      fmt::print(stderr, "\rsweep: {}/{} jobs done, {} not ok, {} elapsed, about {} left   ", done_,
                 total_, failed_, clock(elapsed), clock(left));
    }
  }

  void finish() const {
    if (terminal_ && !lines_ && done_ > 0) fmt::print(stderr, "\n");
  }

 private:
  static std::string clock(double seconds) {
    const auto s = static_cast<long long>(seconds + 0.5);
    return s < 60 ? fmt::format("{} s", s) : fmt::format("{}:{:02} min", s / 60, s % 60);
  }

  std::size_t total_;
  std::size_t done_ = 0;
  std::size_t failed_ = 0;
  bool terminal_;
  bool lines_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

RunOutcome run_jobs(const std::vector<Job>& pending, const Spec& spec, const fs::path& out,
                    std::size_t parallel, bool verbose) {
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  struct sigaction old_int {
  }, old_term{};
  sigaction(SIGINT, &action, &old_int);
  sigaction(SIGTERM, &action, &old_term);
  // A child's end is waited for as a signal, so that the next job starts at
  // once; SIGINT and SIGTERM still interrupt the wait.
  sigset_t chld, old_mask;
  sigemptyset(&chld);
  sigaddset(&chld, SIGCHLD);
  sigprocmask(SIG_BLOCK, &chld, &old_mask);

  ReferenceCache references;
  Progress progress(pending.size(), verbose);
  std::map<pid_t, Running> running;
  std::size_t next = 0;
  while ((next < pending.size() || !running.empty()) && g_interrupted == 0) {
    while (running.size() < parallel && next < pending.size() && g_interrupted == 0) {
      const Job& job = pending[next++];
      const pid_t pid = spawn_job(job, spec, out, references.get(job));
      running[pid] = {job, std::chrono::steady_clock::now()};
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      const auto it = running.find(pid);
      if (it == running.end()) continue;
      progress.job_done(finish_job(it->second, status, out));
      running.erase(it);
      continue;
    }
    const auto now = std::chrono::steady_clock::now();
    for (auto& [child, r] : running) {
      if (!r.timed_out && std::chrono::duration<double>(now - r.start).count() > spec.timeout) {
        r.timed_out = true;
        ::kill(-child, SIGKILL);  // its process group
      }
    }
    const timespec wait = {0, 50'000'000};  // and look at the time limits again
    sigtimedwait(&chld, nullptr, &wait);
  }
  progress.finish();
  const int interrupted = g_interrupted.exchange(0);
  if (interrupted != 0) {
    // Stop the jobs still running; none of them is recorded, so --resume
    // runs them again. Every finished job's files are complete.
    for (const auto& [child, r] : running) ::kill(-child, SIGKILL);
    for (const auto& [child, r] : running) waitpid(child, nullptr, 0);
  }
  sigprocmask(SIG_SETMASK, &old_mask, nullptr);
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  if (interrupted == 0) return {};
  return {interrupted, running.size() + (pending.size() - next)};
}

}  // namespace modalbench::sweep
