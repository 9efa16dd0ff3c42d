#include "bench/sweep/jobs.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <thread>

#include <fmt/format.h>

#include "bench/common/json.h"
#include "bench/common/process.h"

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

pid_t spawn_job(const Job& job, const Spec& spec, const fs::path& out) {
  const fs::path dir = out / job.folder;
  fs::create_directories(dir);
  const std::int64_t every =
      spec.output_every > 0 ? spec.output_every
                            : std::max<std::int64_t>(1, job.steps / (spec.trajectory_rows - 1));
  std::vector<std::string> args = {"modalbench",     "run",
                                   "--engine",       job.engine,
                                   "--scenario",     job.scenario,
                                   "--dt",           fmt::format("{:.17g}", job.dt),
                                   "--output-every", std::to_string(every),
                                   "--out",          dir.string()};
  args.push_back("--trajectory-digits");
  args.push_back(std::to_string(spec.trajectory_digits));
  if (spec.duration) {
    args.push_back("--duration");
    args.push_back(fmt::format("{:.17g}", *spec.duration));
  }
  // Its own process group: a Ctrl-C at the terminal reaches the sweep only,
  // which stops the jobs itself and records none of them as crashed.
  return spawn_logged("/proc/self/exe", std::move(args), (dir / "log.txt").string(),
                      {.working_dir = "", .own_group = true}, "a job");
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

class Progress {
 public:
  Progress(std::size_t total) : total_(total), terminal_(::isatty(STDERR_FILENO) == 1) {}

  void job_done(const Json& status) {
    ++done_;
    const std::string s = status["status"].get<std::string>();
    if (s != "ok") ++failed_;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = elapsed / static_cast<double>(done_) * static_cast<double>(total_ - done_);
    if (terminal_) {
      fmt::print(stderr, "\rsweep: {}/{} jobs done, {} not ok, ETA {:.0f} s   ", done_, total_,
                 failed_, eta);
    } else {
      fmt::print(stderr, "sweep: [{}/{}] {} {} dt {}: {}{} ({:.2f} s)\n", done_, total_,
                 status["engine"].get<std::string>(), status["scenario"].get<std::string>(),
                 status["dt"].get<double>(), s,
                 status["message"].get<std::string>().empty()
                     ? ""
                     : ": " + status["message"].get<std::string>(),
                 status["wall_seconds"].get<double>());
    }
  }

  void finish() const {
    if (terminal_) fmt::print(stderr, "\n");
  }

 private:
  std::size_t total_;
  std::size_t done_ = 0;
  std::size_t failed_ = 0;
  bool terminal_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

RunOutcome run_jobs(const std::vector<Job>& pending, const Spec& spec, const fs::path& out,
                    std::size_t parallel) {
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  struct sigaction old_int {
  }, old_term{};
  sigaction(SIGINT, &action, &old_int);
  sigaction(SIGTERM, &action, &old_term);

  Progress progress(pending.size());
  std::map<pid_t, Running> running;
  std::size_t next = 0;
  while ((next < pending.size() || !running.empty()) && g_interrupted == 0) {
    while (running.size() < parallel && next < pending.size() && g_interrupted == 0) {
      const Job& job = pending[next++];
      running[spawn_job(job, spec, out)] = {job, std::chrono::steady_clock::now()};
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
        ::kill(child, SIGKILL);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  progress.finish();
  const int interrupted = g_interrupted.exchange(0);
  if (interrupted != 0) {
    // Stop the jobs still running; none of them is recorded, so --resume
    // runs them again. Every finished job's files are complete.
    for (const auto& [child, r] : running) ::kill(child, SIGKILL);
    for (const auto& [child, r] : running) waitpid(child, nullptr, 0);
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  if (interrupted == 0) return {};
  return {interrupted, running.size() + (pending.size() - next)};
}

}  // namespace modalbench::sweep
