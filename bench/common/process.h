// Child processes of the commands (the sweep's jobs, the report's gnuplot),
// and the time and machine their results record.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace modalbench {

struct SpawnOptions {
  std::string working_dir;  ///< the child's current folder; empty: ours
  bool own_group = false;   ///< a process group of its own (Ctrl-C reaches only us)
};

/// Starts `program` with `args` (args[0] is its name) and stdin and stdout on
/// /dev/null, stderr written to `log` (created or emptied); returns its pid.
/// The child dies with the calling thread (SIGKILL, PR_SET_PDEATHSIG, as the
/// job pool's jobs do), so that a command killed in any way leaves no child
/// running; it starts with no signal blocked and SIGINT and SIGTERM at their
/// default. Throws std::runtime_error, saying `what` could not start and why.
pid_t spawn_logged(const std::string& program, std::vector<std::string> args,
                   const std::string& log, const SpawnOptions& options, const std::string& what);

/// A child started by spawn_logged with own_group, and when (steady_seconds).
struct Child {
  pid_t pid = -1;
  double start = 0.0;
};

/// How the child wait_any() reports on ended.
struct ChildEnd {
  enum class Kind { kExited, kSignaled, kTimedOut };
  std::size_t index = 0;  ///< which of the children
  Kind kind = Kind::kExited;
  int code = 0;  ///< kExited: the exit code; kSignaled: the signal
};

/// Thrown when the command got SIGINT or SIGTERM while an InterruptGuard
/// held them: its children have been killed, and what it was building goes
/// as the exception unwinds. The command then exits 128 + signal.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal);
  int signal() const { return signal_; }

 private:
  int signal_;
};

/// Holds SIGINT and SIGTERM for as long as it lives: they are recorded, not
/// acted on, until check() or wait_any() throws Interrupted, so that the
/// command kills its children and removes its temporaries on the way out
/// instead of dying with them in place. Restores the signals' earlier
/// handling when it goes.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  /// Throws Interrupted when a signal was recorded.
  static void check();
};

/// Waits until one of `children` (non-empty) ends, and reaps it; or until
/// one has run `timeout` seconds (0: no limit), when every child's process
/// group is killed and reaped and the one that ran out is reported
/// kTimedOut. When an InterruptGuard records a signal meanwhile, every
/// child's process group is killed and reaped and Interrupted thrown.
ChildEnd wait_any(const std::vector<Child>& children, double timeout);

/// Kills the process group of each child (SIGKILL) and reaps it.
void kill_children(const std::vector<Child>& children);

/// A steady clock in seconds, for Child::start.
double steady_seconds();

/// In a child just forked from `parent`, before its own work: its own
/// process group if `own_group`, killed when the parent dies (and exits with
/// `exit_code` if the parent is already gone), SIGINT and SIGTERM at their
/// defaults and no signal blocked. Only async-signal-safe calls, so that it
/// may run before an exec.
void become_child(pid_t parent, bool own_group, int exit_code);

/// The time now in UTC, formatted by strftime's `format`.
std::string utc_now(const char* format);

/// The CPU's model name (/proc/cpuinfo), or "unknown".
std::string cpu_model();

}  // namespace modalbench
