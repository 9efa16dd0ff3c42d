// Reading what modalbench-bench wrote (Google Benchmark's JSON,
// --benchmark_format=json or --benchmark_out): the time per step of each
// benchmark, the median over its repetitions, and the context it ran in; and
// joining it with a sweep's summary into the work-precision table.
//
// Benchmark names (bench/timing/step_bench.cc):
//   step/<engine>:<variant>/<scenario>[/dt=<dt>]  the adapter's step()
//   step_readback/<engine>:<variant>/<scenario>   step() then state()
//   engine_step/<engine>:<variant>/<scenario>     Simulation::engine_steps
//   overhead/<engine>:<variant>/<scenario>        both, side by side (counters)
//   floor/<integrator>/<scenario>                 core's rk4 / semi-implicit-euler
//   reference/...                                 the nonlinear reference
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bench/records/json.h"

namespace modalbench {

/// One benchmark of a modalbench-bench run.
struct BenchmarkTiming {
  std::string name;      ///< "step/mujoco:euler/paper/dt=0.01", as the JSON names it
  std::string kind;      ///< "step", "step_readback", "engine_step", "overhead", "floor", ...
  std::string subject;   ///< "mujoco:euler"; for "floor", "rk4" or "semi-implicit-euler"
  std::string scenario;  ///< "paper"; empty for "reference"
  double dt = 0.0;       ///< s, from the benchmark's "dt" counter; 0 where it has none
  /// CPU time per iteration (one step), ns, Google Benchmark's "cpu_time":
  /// the median over the repetitions, or the one run's time without
  /// repetitions. NaN when the benchmark reported an error.
  double ns_per_step = 0.0;
  double ns_min = 0.0, ns_max = 0.0;  ///< over the repetitions
  int repetitions = 0;                ///< runs the median is over
  /// The relative spread (docs/timing.md): the interquartile range of the
  /// repetitions' CPU times divided by their median, (Q3 - Q1) / median,
  /// quartiles interpolated linearly between the sorted times. Unknown
  /// (nullopt) with fewer than two repetitions in the file, or an error.
  std::optional<double> spread;
  /// The user counters (items_per_second, dt, step_over_engine, ...), each
  /// the median over the repetitions like the time.
  std::map<std::string, double> counters;
  std::string error;  ///< Google Benchmark's error_message (refused, diverged); empty if none
  /// Timed by an external engine's driver in its own process, over its own
  /// stepping loop (the "driver_timed" counter is 1), not by Google
  /// Benchmark around the adapter: docs/timing.md says what it includes.
  bool driver_timed = false;
};

struct BenchmarkResults {
  std::string path;  ///< the file read
  std::vector<BenchmarkTiming> timings;
  /// The JSON's "context": Google Benchmark's own (host_name, date,
  /// num_cpus, mhz_per_cpu, cpu_scaling_enabled, library_build_type) and
  /// modalbench's (modalbench_commit, build_type, cxx_flags, compiler,
  /// cpu_model, engine.<name>.version, engine.<name>.precision, reset),
  /// every value as text.
  std::map<std::string, std::string> context;
  /// The machine's load average over 1, 5 and 15 minutes when the run
  /// started and when it ended (context "load_average_before" and
  /// "load_average_after", as modalbench-bench records them); nullopt when
  /// the file does not say (an older file, or JSON printed to stdout, which
  /// is written before the run ends and so has no "after").
  std::optional<std::array<double, 3>> load_before, load_after;

  /// The timing of `kind` for `subject` on `scenario` at `dt` (0: any dt),
  /// or null.
  const BenchmarkTiming* find(std::string_view kind, std::string_view subject,
                              std::string_view scenario, double dt = 0.0) const;
};

/// Whether any timing of `subject` ("mujoco3:euler") was timed by its
/// engine's driver.
bool driver_timed(const BenchmarkResults& bench, std::string_view subject);

/// Whether two timings can be told apart (docs/timing.md, "Repetitions, spread and ties").
enum class Tie {
  kTie,         ///< the medians differ by no more than their spreads allow
  kDiffer,      ///< they differ by more: the one with the lower median is faster
  kCannotTell,  ///< a spread is unknown (one repetition) or a timing has an error
};

/// A and B tie when their medians differ by no more than half the sum of
/// their interquartile ranges: |m_A - m_B| <= (spread_A m_A + spread_B m_B) / 2,
/// that is, when the bands median +- half the interquartile range overlap.
Tie timings_tie(const BenchmarkTiming& a, const BenchmarkTiming& b);

/// The allowance of timings_tie: (spread_A m_A + spread_B m_B) / 2, in ns;
/// nullopt when it cannot tell.
std::optional<double> tie_allowance_ns(const BenchmarkTiming& a, const BenchmarkTiming& b);

/// Two columns of one run that contradict each other: a part of a step with
/// read-back (the adapter's step, or the engine's own step) timed above the
/// step with read-back, by more than their spreads allow or by any amount
/// when a spread is unknown.
struct ColumnDisagreement {
  std::string subject;    ///< "mujoco:rk4"
  std::string scenario;   ///< "paper"
  std::string part;       ///< the benchmark that should cost less: "engine_step/mujoco:rk4/paper"
  std::string whole;      ///< the one that should cost more: "step_readback/mujoco:rk4/paper"
  double part_ns = 0.0;   ///< its median, ns per step
  double whole_ns = 0.0;  ///< its median
  double excess = 0.0;    ///< part_ns / whole_ns - 1: how far above, relative (> 0)
  /// What the spreads allow, relative to whole_ns: tie_allowance_ns / whole_ns;
  /// nullopt when a spread is unknown.
  std::optional<double> allowed;
  /// kDiffer when the excess is beyond the spreads; kCannotTell when a
  /// spread is unknown (the order is reversed, by how much it cannot say).
  Tie verdict = Tie::kCannotTell;
};

/// Checks that the columns measured in one run agree, for every subject and
/// scenario that has them (without error): step <= step_readback and
/// engine_step <= step_readback, where step is step/<subject>/<scenario> at
/// the scenario's own dt. Returns each pair whose order is reversed and
/// does not tie (step first, then engine_step, per subject in the order of
/// the file's engine_step and step_readback benchmarks); empty when they
/// all agree. A disagreement says the machine was busy while the run was
/// timed. (engine_step against step is overhead/'s side-by-side ratio.)
std::vector<ColumnDisagreement> column_disagreements(const BenchmarkResults& bench);

/// The median over the file's timings of kind `kind` (every kind when
/// empty) whose spread is known, of their relative spread; nullopt when
/// none has one.
std::optional<double> median_spread(const BenchmarkResults& bench, std::string_view kind = "");

/// Reads a modalbench-bench JSON file. Throws InputError naming the file
/// (and the field) when it is missing, not JSON, or not Google Benchmark's
/// format.
BenchmarkResults read_benchmark_results(const std::string& path);

/// The work-precision table: each row of a sweep's summary (summary.json's
/// rows) that has a step/ timing at its variant, scenario and dt, with
/// its status and rms_theta_vs_nonlinear, ns_per_step (median),
/// cpu_seconds_per_simulated_second (ns_per_step 1e-9 / dt) and
/// real_time_factor (its inverse). Rows of the sweep
/// without a timing are left out (and counted in `unmatched`).
struct WorkPrecision {
  Json rows;  ///< array of objects
  int unmatched = 0;
};
WorkPrecision work_precision(const Json& summary, const BenchmarkResults& bench);

}  // namespace modalbench
