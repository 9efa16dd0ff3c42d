// Child processes of the commands (the sweep's jobs, the report's gnuplot),
// and the time and machine their results record.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace modalbench {

struct SpawnOptions {
  std::string working_dir;  ///< the child's current folder; empty: ours
  bool own_group = false;   ///< a process group of its own (Ctrl-C reaches only us)
};

/// Starts `program` with `args` (args[0] is its name) and stdin and stdout on
/// /dev/null, stderr written to `log` (created or emptied); returns its pid.
/// Throws std::runtime_error, saying `what` could not start and why.
pid_t spawn_logged(const std::string& program, std::vector<std::string> args,
                   const std::string& log, const SpawnOptions& options, const std::string& what);

/// The time now in UTC, formatted by strftime's `format`.
std::string utc_now(const char* format);

/// The CPU's model name (/proc/cpuinfo), or "unknown".
std::string cpu_model();

}  // namespace modalbench
