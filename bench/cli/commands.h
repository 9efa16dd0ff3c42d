// The subcommands of the `modalbench` command-line tool. Each returns the
// process exit code, or throws: InputError for bad input (exit 2), any other
// exception for a failure (exit 1).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bench/report/report.h"
#include "scenarios/scenario.h"

namespace modalbench::cli {

/// The options every command that reads a scenario shares.
struct ScenarioOptions {
  std::string scenario = "paper";  ///< built-in name or .toml path
  std::vector<std::string> sets;   ///< "name=value" overrides, in order
  std::vector<Override> extra;     ///< overrides from dedicated flags (--dt)

  /// The scenario with every override applied and validated.
  Scenario resolve() const;
};

int run_list();

struct RunOptions {
  std::string engine;  ///< "engine:variant"
  ScenarioOptions scenario;
  std::vector<std::string> engine_options;  ///< "name=value"
  std::string out;                          ///< results folder, or empty
  bool json = false;
  std::int64_t output_every = 0;  ///< trajectory.csv keeps every Nth step; 0: automatic
  int trajectory_digits = 0;      ///< significant digits in trajectory.csv; 0: exact
};
int run_run(const RunOptions& options);

struct SweepOptions {
  std::string config;  ///< sweep file; empty: the built-in default sweep
  // Each overrides the file's when given (an empty value is an error).
  std::optional<std::string> engines;    ///< comma-separated globs
  std::optional<std::string> scenarios;  ///< comma-separated names or paths
  std::optional<std::string> dts;        ///< comma-separated time steps
  std::optional<std::string> duration;   ///< overrides every scenario's
  int jobs = 0;                          ///< concurrent jobs; 0: the number of cores
  std::string out;
  bool resume = false;
  bool verbose = false;              ///< a line per job on a terminal too
  std::optional<std::string> shard;  ///< "I/N"
  std::int64_t output_every = 0;     ///< trajectory.csv stride; 0: from trajectory_rows
};
int run_sweep(const SweepOptions& options);

struct MergeOptions {
  std::vector<std::string> inputs;
  std::string out;
};
int run_merge(const MergeOptions& options);

struct AnalyzeOptions {
  ScenarioOptions scenario;
  bool json = false;
};
int run_analyze(const AnalyzeOptions& options);

struct ReferenceOptions {
  ScenarioOptions scenario;
  std::string out;
};
int run_reference(const ReferenceOptions& options);

struct TimingOptions {
  std::string bench;  ///< modalbench-bench's JSON
  std::string csv;    ///< also write the table here, or empty
};
int run_timing(const TimingOptions& options);

struct WorkPrecisionOptions {
  std::string results;  ///< a sweep's results folder
  std::string bench;    ///< modalbench-bench's JSON
  std::string out;      ///< the CSV to write
};
int run_workprecision(const WorkPrecisionOptions& options);

struct CostOptions {
  std::string results;                 ///< a sweep's results folder
  std::string bench;                   ///< modalbench-bench's JSON
  std::vector<std::string> scenarios;  ///< only these; empty: every scenario of the sweep
  std::string out;                     ///< also write the CSV here, or empty
  bool json = false;                   ///< print JSON instead of the tables
};
int run_cost(const CostOptions& options);

struct FrfOptions {
  std::string engine;                ///< "engine:variant"
  ScenarioOptions scenario;          ///< main.cc makes `forced` its default
  std::optional<std::string> omega;  ///< comma-separated rad/s; default: the default grid
  int jobs = 0;                      ///< points at a time; 0: the number of cores
  std::string out;
};
int run_frf(const FrfOptions& options);

using ReportOptions = report::Options;
int run_report(const ReportOptions& options);

}  // namespace modalbench::cli
