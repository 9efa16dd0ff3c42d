// A job's identity (docs/results-format.md, section 4): which job of which
// sweep a job folder's files belong to, recorded in its status.json so that
// a folder copied onto another job's, or left by another sweep, is told
// apart from the job it stands in for (damage, never a result).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bench/records/json.h"
#include "bench/records/manifest.h"
#include "scenarios/scenario.h"

namespace modalbench {

struct JobIdentity {
  std::string engine;           ///< engine:variant (an external job's tool:variant)
  std::string scenario;         ///< the scenario's name
  std::string scenario_digest;  ///< scenario_digest of its values
  double dt = 0.0, duration = 0.0;
  std::int64_t output_every = 1;  ///< steps of dt between trajectory.csv's rows
  std::string sweep;              ///< sweep_digest of the sweep's inputs

  friend bool operator==(const JobIdentity&, const JobIdentity&) = default;
};

/// 16 hex digits of a 64-bit FNV-1a hash of `text`: a short name for a
/// set of values, which two different sets are not expected to share.
std::string digest(std::string_view text);

/// The digest of every value of a scenario but its dt and duration (which
/// an identity records apart): its parameters and initial conditions, so
/// that `--set k=200` differs from the scenario it changes.
std::string scenario_digest(const Scenario& s);

/// The digest of a sweep's inputs (manifest.json's "inputs"); every shard
/// of one sweep has the same.
std::string sweep_digest(const SweepInputs& inputs);

/// The identity in words, for messages: "mujoco:rk4 on paper (parameters
/// 0123abcd...), dt 0.001 s, duration 0.05 s, every 1 step, sweep 4567...".
std::string describe(const JobIdentity& id);

/// status.json's "identity" object, and back (InputError naming the file
/// and field).
Json to_json(const JobIdentity& id);
JobIdentity read_identity(const JsonField& j);

/// "" when `found` (none: a file written before identities were recorded)
/// is `expected`; else why the files under `dir` are not the expected
/// job's, naming both identities.
std::string identity_problem(const std::string& file, const std::optional<JobIdentity>& found,
                             const JobIdentity& expected);

/// The scenario of `inputs` (resolved from its names and files) named
/// `name`, if it has one. Throws InputError when one cannot be read.
std::optional<Scenario> sweep_scenario(const SweepInputs& inputs, const std::string& name);

/// The time steps the sweep of `inputs` ran its scenario named `name` at
/// (its own [scenario_dt] or the sweep's), or nullopt when it ran no
/// scenario of that name. Throws InputError when one cannot be read.
std::optional<std::vector<double>> sweep_dts(const SweepInputs& inputs, const std::string& name);

/// "" when `theirs` (a trajectory's scenario, scored) has the values of
/// the sweep's scenario of its name (`inputs`' scenarios resolved, none of
/// that name: ""); else why not, naming both digests and every value that
/// differs. Throws InputError when a scenario of the sweep cannot be read.
std::string scenario_mismatch(const Scenario& theirs, const SweepInputs& inputs);

}  // namespace modalbench
