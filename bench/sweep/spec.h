// What a sweep is: its inputs (from a sweep file and the command line) and
// the job matrix they expand to, engine variants x scenarios x time steps,
// in one fixed order that shards, resumes and merges rely on.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bench/records/job_identity.h"
#include "bench/records/json.h"
#include "bench/records/manifest.h"
#include "scenarios/scenario.h"

namespace modalbench::sweep {

/// The sweep's inputs, as its manifest records them.
using Spec = SweepInputs;
using modalbench::EngineOption;
using modalbench::EngineOptions;
using modalbench::options_for;
using modalbench::scope_rank;

/// The time steps of `scenario` (as `scenarios` gives it): its own, or the
/// sweep's.
const std::vector<double>& dts_of(const Spec& spec, const std::string& scenario);

/// One job of the matrix: one variant on one scenario at one time step.
struct Job {
  std::string engine;    ///< engine:variant
  std::string scenario;  ///< as given
  std::string scenario_name;
  Scenario resolved;  ///< with the job's dt and the sweep's duration
  double dt = 0.0;
  std::int64_t steps = 0;
  std::string folder;     ///< under the results folder
  EngineOptions options;  ///< the sweep's engine options for this variant (options_for)
  /// What its status.json must record (identity.output_every is the stride
  /// its trajectory.csv is written with).
  JobIdentity identity;
};

/// scenarios/default-sweep.toml, compiled in.
std::string_view default_sweep_toml();

/// Reads a sweep file (engines, scenarios, dt, and optionally the
/// [scenario_dt] table of scenarios' own time steps, duration,
/// trajectory_rows, trajectory_digits, timeout, and the engine_options
/// tables: `[engine_options]` for every variant, `[engine_options.ode]`
/// for an engine's, `[engine_options."ode:quickstep"]` for a variant's,
/// each `name = value` with a number or text) into `spec`, and its engine
/// patterns (globs, expanded by expand_engines). `source` names the file in
/// errors. Throws InputError.
void read_sweep_file(std::string_view text, const std::string& source, Spec& spec,
                     std::vector<std::string>& engine_patterns);

/// `--engine-opt [SCOPE:]NAME=VALUE` (SCOPE "engine" or "engine:variant";
/// none: every variant of the sweep). Throws InputError.
EngineOption parse_engine_option(const std::string& item);

/// The comma-separated items of a command-line list. Throws InputError for
/// an empty list or item, naming `option`.
std::vector<std::string> split_list(const std::string& text, const char* option);

/// A positive finite number, or InputError naming `where`.
double positive_number(const std::string& text, const std::string& where);

/// Every job of the matrix, engine-major. Scenarios are resolved here, so a
/// bad one stops the sweep before any job starts.
std::vector<Job> job_matrix(const Spec& spec);

/// The jobs of shard `shard` ("I/N"): every Nth job from the Ith. Throws
/// InputError for a malformed shard.
std::vector<Job> shard_jobs(const std::vector<Job>& jobs, const std::string& shard);

}  // namespace modalbench::sweep
