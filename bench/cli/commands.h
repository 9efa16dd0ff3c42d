// The subcommands of the `modalbench` command-line tool. Each returns the
// process exit code, or throws: InputError for bad input (exit 2), any other
// exception for a failure (exit 1).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

// With CLI11 in the same translation unit, GCC 12 at -O3 reports a false
// null dereference inside nlohmann::json's inlined accessors; their header is
// included here first, with that warning off for it alone.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <nlohmann/json.hpp>
#pragma GCC diagnostic pop
#include <CLI/CLI.hpp>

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

/// Adds --scenario and --set to a command.
void add_scenario_options(CLI::App* cmd, ScenarioOptions& options);
/// A flag that is a named --set override (--dt 1e-4 means --set dt=1e-4, with
/// the same validation), kept apart so that errors name the flag.
void add_override_flag(CLI::App* cmd, ScenarioOptions& options, const std::string& field,
                       const std::string& help);

/// A command as main dispatches it: its subcommand, and its body bound to the
/// options that subcommand's parsing fills in.
struct Command {
  CLI::App* app;
  std::function<int()> run;
};

// Each command's file declares its subcommand and options on `app` here, so
// that a command's options live beside its body; main calls them in the
// order the help lists them.
Command add_list_command(CLI::App& app);
Command add_run_command(CLI::App& app);
Command add_sweep_command(CLI::App& app);
Command add_merge_command(CLI::App& app);
Command add_analyze_command(CLI::App& app);
Command add_reference_command(CLI::App& app);
Command add_timing_command(CLI::App& app);
Command add_workprecision_command(CLI::App& app);
Command add_cost_command(CLI::App& app);
Command add_frf_command(CLI::App& app);
Command add_score_command(CLI::App& app);
Command add_stability_command(CLI::App& app);
Command add_report_command(CLI::App& app);
Command add_compare_command(CLI::App& app);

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
  bool stability = false;                   ///< also the stability search into <out>/stability/
  bool verbose = false;                     ///< a line per job on a terminal too
  std::optional<std::string> shard;         ///< "I/N"
  std::int64_t output_every = 0;            ///< trajectory.csv stride; 0: from trajectory_rows
  std::vector<std::string> engine_options;  ///< "[ENGINE[:VARIANT]:]NAME=VALUE"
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
  ScenarioOptions scenario;          ///< frf.cc makes `forced` its default
  std::optional<std::string> omega;  ///< comma-separated rad/s; default: the default grid
  int jobs = 0;                      ///< points at a time; 0: the number of cores
  std::string out;
};
int run_frf(const FrfOptions& options);

struct ScoreOptions {
  std::optional<std::string> scenario;  ///< --scenario; else the file's header's
  std::vector<std::string> sets;        ///< "name=value" overrides
  std::string trajectory;               ///< the trajectory file
  std::optional<std::string> dt;        ///< --dt; else the header's, else the rows' interval
  std::optional<std::string> name;      ///< TOOL:VARIANT; else the header's
  std::string out;                      ///< folder, a sweep's results folder, or empty
  bool json = false;
};
int run_score(const ScoreOptions& options);

struct StabilityOptions {
  std::vector<std::string> engines;  ///< "engine:variant" names or globs
  ScenarioOptions scenario;
  std::vector<std::string> engine_options;  ///< "name=value", for every variant
  int jobs = 0;                             ///< variants at a time; 0: the number of cores
  std::string out;                          ///< results folder, new or empty; or empty
  bool json = false;
};
int run_stability(const StabilityOptions& options);

struct CompareOptions {
  std::string before, after;              ///< results folders
  std::string bench_before, bench_after;  ///< modalbench-bench JSONs, both or neither
  std::string variants;                   ///< "BEFORE,AFTER": two variants compared, or empty
  std::string tolerance = "1e-6";         ///< relative; text, so that a bad one is named
  std::string out;                        ///< folder for compare.md and compare.json, or empty
  int limit = 40;                         ///< rows of each table on stdout; 0: all
};
/// Exit 1 when an accuracy metric or a status got worse, else 0.
int run_compare(const CompareOptions& options);

using ReportOptions = report::Options;
int run_report(const ReportOptions& options);

}  // namespace modalbench::cli
