#include "bench/sweep/jobs.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "bench/common/job_pool.h"
#include "bench/records/json.h"
#include "bench/records/metrics.h"
#include "bench/records/status.h"
#include "bench/run/run.h"
#include "bench/run/run_files.h"
#include "core/error.h"
#include "core/input_file.h"
#include "engines/registry.h"

namespace modalbench::sweep {

namespace fs = std::filesystem;

namespace {

// ---- running the jobs ----------------------------------------------------

// The references of each scenario and dt, built by the sweep the first time
// one of its jobs starts and inherited by every job's process: built once,
// not once per variant.
class ReferenceCache {
 public:
  std::shared_ptr<const References> get(const Job& job) {
    if (const auto* found = find(job)) return *found;
    try {
      cache_.push_back(References::make(job.resolved, job.dt));
    } catch (const std::exception&) {
      return nullptr;  // the job itself reports why
    }
    return cache_.back();
  }

  /// Builds the references of the first of `jobs` (from the last one
  /// looked at) that has none yet, while the jobs running keep every core
  /// busy; false when every job's are built (or cannot be).
  bool build_ahead(const std::vector<Job>& jobs) {
    for (; ahead_ < jobs.size(); ++ahead_) {
      if (find(jobs[ahead_]) == nullptr) {
        get(jobs[ahead_++]);
        return ahead_ < jobs.size();
      }
    }
    return false;
  }

 private:
  const std::shared_ptr<const References>* find(const Job& job) const {
    for (const auto& r : cache_) {
      if (r->parameters == job.resolved.parameters && r->initial == job.resolved.initial_state() &&
          r->dt == job.dt && r->times.size() == static_cast<std::size_t>(job.steps) + 1) {
        return &r;
      }
    }
    return nullptr;
  }

  std::vector<std::shared_ptr<const References>> cache_;
  std::size_t ahead_ = 0;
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
    write_run_files(r, metrics_json(r), dir.string(), job.identity.output_every,
                    spec.trajectory_digits);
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

// Records how a job ended in its status.json (written last: its presence
// marks the job done, for --resume).
JobStatus finish_job(const Job& job, const JobEnd& end, const fs::path& out) {
  const fs::path dir = out / job.folder;
  JobStatus s;
  s.engine = job.engine;
  s.scenario = job.scenario_name;
  s.dt = job.dt;
  s.folder = job.folder;
  s.wall_seconds = end.wall_seconds;
  s.identity = job.identity;
  if (end.kind == JobEnd::Kind::kTimedOut) {
    s.status = "timed_out";
    s.message = "stopped after the time limit";
  } else if (end.kind == JobEnd::Kind::kSignaled) {
    s.status = "crashed";
    s.signal = strsignal(end.signal);
    s.message = last_log_line((dir / "log.txt").string());
  } else {
    s.exit_code = end.exit_code;
    if (end.exit_code == 0) {
      // A job that says it succeeded but left no readable metrics failed.
      try {
        s.status = read_metrics((dir / "metrics.json").string()).diverged ? "diverged" : "ok";
      } catch (const InputError&) {
        s.status = "failed";
      }
    } else {
      s.status = end.exit_code == 2 ? "refused" : "failed";
      s.message = last_log_line((dir / "log.txt").string());
    }
  }
  write_json((dir / "status.json").string(), to_json(s));
  return s;
}

// What the sweep shows while it runs: on a terminal one line rewritten in
// place; otherwise, or with --verbose, one line per job.
class Progress {
 public:
  Progress(std::size_t total, bool verbose)
      : total_(total), terminal_(::isatty(STDERR_FILENO) == 1), lines_(verbose || !terminal_) {}

  void job_done(const JobStatus& status) {
    ++done_;
    if (status.status != "ok") ++failed_;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double left = elapsed / static_cast<double>(done_) * static_cast<double>(total_ - done_);
    if (lines_) {
      fmt::print(stderr, "{}sweep: [{}/{}] {} {} dt {}: {}{} ({:.2f} s)\n", terminal_ ? "\r" : "",
                 done_, total_, status.engine, status.scenario, status.dt, status.status,
                 status.message.empty() ? "" : ": " + status.message,
                 status.wall_seconds.value_or(0.0));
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
  ReferenceCache references;
  Progress progress(pending.size(), verbose);
  // Each job in a child process forked from the sweep, which has every
  // engine loaded and the references built: no program to load, nothing to
  // compute again. stdout and stderr go to the job's log.txt. A Ctrl-C
  // stops the sweep and its jobs, recording none of them as crashed.
  auto make = [&](std::size_t i) {
    const Job& job = pending[i];
    const fs::path dir = out / job.folder;
    fs::create_directories(dir);
    std::shared_ptr<const References> refs = references.get(job);
    return PoolJob{(dir / "log.txt").string(),
                   [&job, &spec, dir, refs](int) { return run_job(job, spec, dir, refs); }};
  };
  auto done = [&](std::size_t i, const JobEnd& end) {
    progress.job_done(finish_job(pending[i], end, out));
  };
  // While the jobs running keep every core busy, the sweep builds the
  // references of the jobs to come, so that no job waits for its own.
  const PoolOutcome outcome = run_pool(pending.size(), make, done,
                                       {parallel, spec.timeout, /*catch_interrupts=*/true,
                                        [&] { return references.build_ahead(pending); }});
  progress.finish();
  // The jobs an interruption stopped are not recorded, so --resume runs
  // them again. Every finished job's files are complete.
  return {outcome.interrupted, outcome.unfinished};
}

}  // namespace modalbench::sweep
