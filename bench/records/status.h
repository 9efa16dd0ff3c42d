// A job's status.json (docs/results-format.md, section 4): how a sweep's
// job ended, written last so that its presence marks the job done; and an
// external job's, which `score --out` writes into a sweep's folder.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "bench/records/job_identity.h"
#include "bench/records/json.h"

namespace modalbench {

/// The statuses a status.json may hold.
inline const std::vector<std::string> kJobStatuses = {"ok",      "diverged",  "refused",  "failed",
                                                      "crashed", "timed_out", "truncated"};

struct JobStatus {
  std::string engine;  ///< "engine:variant" (an external job's "tool:variant")
  std::string scenario;
  double dt = 0.0;
  std::string folder;
  std::optional<double> wall_seconds;  ///< none for an external job
  std::optional<int> exit_code;        ///< none when it was killed
  std::optional<std::string> signal;   ///< the signal that ended a crashed job
  std::string message;                 ///< why it is not ok; "" when it is
  std::string status;                  ///< one of kJobStatuses
  bool external = false;
  std::string tool, tool_version, file;  ///< an external job's
  /// Which job of which sweep the folder's files belong to; none in files
  /// written before it was recorded (damage to every reader that checks it).
  std::optional<JobIdentity> identity;
};

/// status.json's object for `s`.
Json to_json(const JobStatus& s);

/// "" when the external job `s` (read from `file`) records the identity
/// of an external job of the sweep of `inputs`: its own engine, scenario
/// and dt, that sweep's digest, and (for a scenario the sweep has) that
/// scenario's values. Else why not, naming both. Throws InputError when a
/// scenario of the sweep cannot be read.
std::string external_identity_problem(const std::string& file, const JobStatus& s,
                                      const SweepInputs& inputs);

/// Reads a status.json. Throws InputError naming the file and the field
/// when it is missing, not JSON, or of another shape.
JobStatus read_status(const std::string& path);

}  // namespace modalbench
