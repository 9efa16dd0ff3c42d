// Scoring a trajectory another tool wrote (docs/results-format.md): the
// file read and checked against its scenario, then measured with the same
// code as `modalbench run` (bench/run/run.h, measure), and written as a run's
// files or as an external job of a sweep's results folder.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bench/records/json.h"
#include "bench/records/metrics.h"
#include "bench/records/trajectory_header.h"
#include "bench/run/run.h"
#include "core/model.h"
#include "scenarios/scenario.h"

namespace modalbench::score {

/// The columns a trajectory file must have (others are ignored).
inline constexpr const char* kRequiredColumns[5] = {"t", "theta", "x", "thetadot", "xdot"};

/// A trajectory file, read: its header and rows, every number parsed and
/// the times finite and increasing; nothing yet checked against a scenario.
struct TrajectoryFile {
  std::string path;
  TrajectoryHeader header;
  std::vector<double> t;
  std::vector<PlanarState> q;
  std::vector<std::size_t> lines;    ///< the file's line of each row (from 1)
  std::vector<std::string> columns;  ///< the column header's names, in order
};

/// Reads `path`. Throws InputError naming the file, the line and the column
/// for: a file that cannot be read or is not a regular file, a damaged
/// header (read_trajectory_header), a missing or repeated column, a row with another
/// number of fields, a field that is not a number, a time that is not
/// finite or does not increase, no rows.
TrajectoryFile read_trajectory_file(const std::string& path);

/// What the command line adds to the file.
struct ScoreSettings {
  std::optional<std::string> scenario;  ///< --scenario; else the header's
  std::vector<Override> overrides;      ///< --set ...
  std::optional<std::string> dt;        ///< --dt; else the header's; else the rows' interval
  std::optional<std::string> name;      ///< --name TOOL:VARIANT; else the header's
};

/// A scored trajectory: the run's result (its metrics as `run` computes
/// them) and what the file said about itself.
struct Scored {
  RunResult result;
  std::string tool, variant, tool_version;
  // What the header declares of the tool's scheme: "" or none where it
  // does not (unknown, never guessed).
  std::string precision;             ///< "double" or "float"
  std::string scheme;                ///< one of kTrajectorySchemes
  std::optional<int> nominal_order;  ///< of a fixed-step scheme, in dt
  std::string file;                  ///< the trajectory file, as given
  std::size_t rows = 0;              ///< data rows in the file
  std::int64_t sample_every = 1;     ///< steps of dt between rows
  bool truncated = false;            ///< ends before the scenario's duration, not diverged
  std::string status;                ///< "ok", "diverged" or "truncated"
  std::string status_text;           ///< the status in words, with the time
  TextFields header;                 ///< every `# key: value` line of the file
};

/// A TOOL:VARIANT for --name that the naming rule takes (core/names.h, at
/// most 64 characters each) and that is no engine this build runs, derived
/// from what a file gives: each run of characters the rule refuses becomes
/// one '-'; a tool that is an engine's name takes its version after a '-'
/// (else "-external"); nothing left gives "external" and "default".
std::string suggested_name(const std::string& tool, const std::string& variant,
                           const std::string& version);

/// Reads `path`, checks it against the scenario (resolved from `settings`
/// and the file's header) and measures it. Throws InputError naming the
/// file, line and column for every departure from docs/results-format.md:
/// those of read_trajectory_file, a header scenario or dt that the command
/// line contradicts, times that are not every step or every Nth step of dt
/// (a last row at the scenario's end excepted), a first row that is not the
/// scenario's initial state at t = 0, a row past the scenario's duration,
/// a non-finite value followed by finite rows.
Scored score_file(const std::string& path, const ScoreSettings& settings);

/// metrics.json of a scored trajectory: `run`'s fields (wall_seconds and
/// ns_per_step null: the tool's cost is not known) and `truncated`,
/// `truncated_at` and `external`.
Json scored_metrics_json(const Scored& s);

/// The job folder a scored trajectory takes in a sweep's results folder:
/// "external-<tool>-<variant>__<scenario>__dt<dt>".
std::string external_folder_name(const Scored& s);

/// Writes the scored trajectory into `dir`: into a sweep's results folder
/// (one with a manifest.json) as an external job folder beside the sweep's
/// own (trajectory.csv, metrics.json, status.json marked external), built
/// beside it and renamed into place, replacing an earlier external job of
/// the same name; into any other folder (made if missing) as `run --out`
/// writes, metrics.json and trajectory.csv. Returns the folder written.
std::string write_scored(const Scored& s, const Json& metrics, const std::string& dir);

}  // namespace modalbench::score
