// A sweep's manifest.json (docs/results-format.md, section 4): the inputs
// its job matrix expands from, what the results depend on (the binary, the
// machine, the date), the engines and variants, and for a merge the shards
// it came from. The sweep writes it; merge, report, compare, cost and score
// read it.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bench/records/json.h"
#include "bench/records/variant_info.h"

namespace modalbench {

/// Engine options by name, values as text (the engines' EngineOptions).
using EngineOptions = std::map<std::string, std::string>;

/// One engine option of a sweep, and which variants it applies to.
struct EngineOption {
  std::string scope;  ///< "" every variant, "ode" an engine's, "ode:quickstep" one variant's
  std::string name;
  std::string value;          ///< as text, as `--engine-opt` takes it
  bool command_line = false;  ///< given with --engine-opt (overrides the file's)
  std::string source;         ///< where it was given, for errors; not in the manifest
};

/// A sweep's inputs, after the file and the command line: manifest.json's
/// "inputs".
struct SweepInputs {
  std::vector<std::string> engines;    ///< expanded engine:variant names
  std::vector<std::string> scenarios;  ///< as given: names or paths
  std::vector<double> dts;
  /// A scenario's own time steps (keyed by the scenario as `scenarios`
  /// gives it), in place of `dts` for its jobs: the sweep file's
  /// [scenario_dt] table. --dt on the command line clears it.
  std::map<std::string, std::vector<double>> scenario_dts;
  std::optional<double> duration;  ///< overrides every scenario's
  std::int64_t trajectory_rows = 1000;
  int trajectory_digits = 10;
  std::int64_t output_every = 0;  ///< 0: from trajectory_rows
  double timeout = 300.0;         ///< s, per job
  /// In the order given: the file's tables, then the command line's.
  std::vector<EngineOption> engine_options;
};

/// How narrowly option scope `scope` names `variant` (engine:variant): 0
/// every variant (""), 1 its engine, 2 the variant itself; -1 not at all.
int scope_rank(const std::string& scope, const std::string& variant);

/// The options that apply to `variant` (engine:variant): the file's before
/// the command line's, and within each an engine's before a variant's, so
/// that the later and the narrower win.
EngineOptions options_for(const SweepInputs& inputs, const std::string& variant);

/// The inputs as manifest.json's "inputs", and back: the inputs read back
/// are checked field by field (InputError naming the file and field).
Json to_json(const SweepInputs& inputs);
SweepInputs read_sweep_inputs(const JsonField& inputs);

/// What results depend on: the binary that made them and the machine it ran
/// on. "" where a manifest does not say.
struct Provenance {
  std::string modalbench_version, git_commit, compiler, build_type, cxx_flags, cpu;
  std::string date;  ///< UTC, ISO 8601
};

/// A registered engine, as the manifest lists it.
struct EngineEntry {
  std::string name, description;
};

/// One shard a merged manifest came from.
struct MergedShard {
  std::string folder;
  Provenance provenance;
  std::string shard;  ///< "" for none
};

struct Manifest {
  int format_version = kResultsFormatVersion;
  /// A merge's: each field the shards' value where they agree, else
  /// "mixed (see shards)"; the date is the first shard's.
  Provenance provenance;
  SweepInputs inputs;
  std::string shard;  ///< "I/N", "" for none
  std::vector<EngineEntry> engines;
  /// What the results need of each variant of the sweep; empty in
  /// manifests written before it was recorded.
  std::vector<VariantInfo> variants;
  /// A merge's own: the folders merged, where and by what the merge ran
  /// (its date, git_commit and cpu), and each shard's provenance.
  std::vector<std::string> merged_from;
  std::optional<Provenance> merged_on;
  std::vector<MergedShard> shards;
};

/// manifest.json's object of `m`.
Json to_json(const Manifest& m);

/// Reads a manifest.json. Throws InputError naming the file and the field
/// when it is missing, not JSON, or of another shape.
Manifest read_manifest(const std::string& path);

}  // namespace modalbench
