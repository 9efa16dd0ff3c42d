// Running a sweep's jobs: each job a child process forked from the sweep
// (the run of `modalbench run --out` into its own folder), so that an engine
// that aborts, crashes or hangs costs its own job and nothing else; how each
// ended is recorded in its status.json.
#pragma once

#include <cstddef>
#include <filesystem>
#include <vector>

#include "bench/sweep/spec.h"

namespace modalbench::sweep {

/// How a run of jobs ended.
struct RunOutcome {
  int interrupted = 0;         ///< the signal (SIGINT, SIGTERM) that stopped it, or 0
  std::size_t unfinished = 0;  ///< jobs not run or stopped unrecorded, after an interruption
};

/// Runs `jobs` into the results folder `out`, `parallel` at a time, killing
/// any that outlives `spec.timeout`, and prints progress on stderr: one line
/// per job when stderr is not a terminal or `verbose`, else one line
/// rewritten in place. The references each scenario and dt needs are built
/// once, by the sweep, and shared by its jobs. A SIGINT
/// or SIGTERM stops it at once: the jobs still running are killed and left
/// unrecorded (--resume runs them again); every finished job's files are
/// complete.
RunOutcome run_jobs(const std::vector<Job>& jobs, const Spec& spec,
                    const std::filesystem::path& out, std::size_t parallel, bool verbose);

}  // namespace modalbench::sweep
