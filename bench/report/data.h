// A report's data: what `modalbench report` has read of a sweep (and of its
// timings), organised by engine and variant, with the helpers its figures,
// sections and ranking share to read it. Each of those uses this header and
// none uses another's file.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "bench/cost/cost.h"
#include "bench/records/benchmark_results.h"
#include "bench/records/convergence.h"
#include "bench/records/json.h"
#include "bench/records/metrics.h"
#include "bench/records/summary.h"
#include "bench/records/variant_info.h"
#include "bench/report/document.h"
#include "bench/report/results.h"
#include "core/model.h"

namespace modalbench::report {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- numbers as text -------------------------------------------------------

/// 3 significant digits in scientific notation; "-" for a missing value.
std::string sci(double v);
/// `digits` significant digits; "-" for a missing value.
std::string sig(double v, int digits);
/// A time step as the sweep's folders name it.
std::string dt_str(double dt);
/// A scenario's name as the page shows it: "paper (the paper's
/// configuration)", else the name.
std::string scenario_label(const std::string& name);
/// A table cell holding a number.
Cell number(std::string text);

// ---- a summary row's numbers ----------------------------------------------

using Measured = SummaryRow::Measured;

/// A measured value of `row`, NaN where it has none (a job that did not run
/// to the end, or whose files are damaged, or a value not recorded).
double measured(const SummaryRow& row, double Measured::*field);
double measured(const SummaryRow& row, std::optional<double> Measured::*field);
/// Mode `mode` (0 or 1) of a measured pair of `row`, NaN where it has none.
double measured(const SummaryRow& row, ModePair Measured::*field, std::size_t mode);

// ---- what the report is about ---------------------------------------------

// One engine variant of the sweep, with its job at the report's scenario and
// step, and what was read for it.
struct VariantData {
  std::string engine, variant, full;
  std::string id;  // file name part
  int index_in_engine = 0;
  std::optional<VariantInfo> info;  // as the results describe it
  const SummaryRow* row = nullptr;  // the job at the focus scenario and dt, if in the sweep
  std::optional<JobMetrics> metrics;
  std::optional<TrajectoryTable> trajectory;
  std::string status = "absent";
  bool external = false;     // scored from another tool's trajectory file
  std::string tool_version;  // an external tool's version, from its file
};

struct EngineData {
  std::string name;
  std::string id;
  std::vector<std::size_t> variants;  // indices into Report::variants
};

struct Report {
  Results results;
  std::optional<BenchmarkResults> bench;
  std::optional<WorkPrecision> work;
  std::string scenario;                     // the focus scenario
  double default_dt = 0.0;                  // that scenario's own dt
  double dt = 0.0;                          // the sweep's step nearest it
  std::vector<ConvergenceRow> convergence;  // convergence_rows(summary)
  // The cost to each of cost::kTargets of every variant on the focus
  // scenario at its own dt, with a benchmark; what the ranking, the verdict
  // and the coverage read.
  std::vector<cost::VariantCost> focus_costs;
  std::vector<std::string> scenarios;  // of the sweep, in order
  std::vector<double> dts;             // of the sweep, ascending
  std::vector<VariantData> variants;
  std::vector<EngineData> engines;
  std::vector<std::string> missing;  // shown in "What is missing"
  Parameters parameters;             // of the focus scenario
  PlanarState initial;
  bool have_parameters = false;
  int trajectory_digits = 0;  // 0: exact
  double theta_peak = kNaN;   // of the nonlinear reference, focus scenario
};

/// The ranking of engines on the work-precision plane (ranking.cc).
struct Best {
  double value = kNaN;  // cost (s/s) or error (rad)
  std::string variant;
  double dt = kNaN;
  bool upper_bound = false;  // a cost met at the coarsest step already: at most `value`
  double spread = kNaN;      // relative, of the cost's step timings; NaN unknown
};

struct Ranking {
  std::vector<double> targets;  // error, rad
  std::vector<double> budgets;  // cost, s/s
  // [engine][criterion]
  std::vector<std::vector<Best>> fastest, most_accurate;
  std::vector<double> mean_place;
  std::vector<std::size_t> order;  // engines, best first
};

/// The statuses a job can end with, in the order the report counts them.
extern const char* const kStatusWords[8];

/// A job's status in words ("diverged at t = 1.2 s", "crashed (Aborted)").
std::string status_text(const SummaryRow& row);
/// The status of a variant's job as a table cell, marked when not ok.
Cell status_cell(const VariantData& v);
/// "N jobs: N ok, N diverged, ..." of summary.json's rows.
std::string status_counts(const std::vector<SummaryRow>& summary);

/// The convergence row of `v` on `scenario`, or null.
const ConvergenceRow* convergence_row(const Report& r, const VariantData& v,
                                      const std::string& scenario);
/// A convergence row's observed order in words.
std::string order_text(const ConvergenceRow* c);

/// The step/ timing of `v` on the focus scenario at the report's dt, or null
/// when there is none or it reported an error.
const BenchmarkTiming* step_timing(const Report& r, const VariantData& v);

/// The mark of a variant whose timings its engine's driver measured, in
/// its own process (an external engine's), and the footnote that says so.
inline constexpr const char* kDriverMark = " \u2020";
inline constexpr const char* kDriverNote =
    "\u2020 Measured by the engine's driver, in its own process: the time per step of its own "
    "stepping loop, not Google Benchmark's around the adapter in modalbench-bench (an external "
    "engine's; docs/timing.md).";
/// `full` ("mujoco3:euler"), marked when the benchmark's timings of it were
/// measured by its engine's driver.
std::string timed_name(const Report& r, const std::string& full);
/// Whether the benchmark has a variant of the sweep its driver timed.
bool any_driver_timed(const Report& r);

/// One work-precision point of a variant.
struct WorkPoint {
  double cost, error, dt;
  double spread = kNaN;  ///< relative, of the step timing behind `cost`
};
/// The work-precision points of `v` on the focus scenario: (CPU s per
/// simulated s, RMS theta error, dt) of its ok jobs, coarsest dt first.
std::vector<WorkPoint> work_points(const Report& r, const VariantData& v);

/// The report's data from a results folder and (optionally) a benchmark:
/// the focus scenario and dt, every variant and engine, the job each shows,
/// its metrics and trajectory, and every sentence of what is missing.
Report collect(Results results, std::optional<BenchmarkResults> bench);

}  // namespace modalbench::report
