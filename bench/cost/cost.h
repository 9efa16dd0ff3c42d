// Cost to reach an accuracy: from a sweep's summary and modalbench-bench's
// times per step, the CPU time per simulated second (and the dynamics
// evaluations per simulated second) each variant needs to reach an RMS theta
// error, interpolated on its own work-precision points within its
// asymptotic range (bench/sweep/convergence.h), never extrapolated past its
// ladder of steps; and its efficiency at the scenario's own step.
// docs/model.md, "Cost to accuracy", is the rule.
#pragma once

#include <limits>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bench/records/benchmark_results.h"
#include "bench/records/json.h"
#include "bench/records/manifest.h"
#include "bench/records/summary.h"
#include "bench/records/variant_info.h"

namespace modalbench::cost {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The accuracies the report and `modalbench cost` ask for: RMS theta
/// error against the nonlinear reference, rad.
inline constexpr double kTargets[] = {1e-3, 1e-6, 1e-9};

/// One job of a variant's ladder of steps on one scenario.
struct LadderPoint {
  double dt = kNaN;           ///< s
  std::string status;         ///< the job's status ("ok", "diverged", ...)
  double error = kNaN;        ///< RMS theta error against the nonlinear reference, rad
  double cost = kNaN;         ///< CPU s per simulated s (step/ benchmark); NaN: no timing
  double evaluations = kNaN;  ///< dynamics evaluations per step; NaN: not reported
  bool in_range = false;      ///< in the asymptotic range of the convergence analysis
};

/// A variant's jobs on one scenario, coarsest dt first.
struct Ladder {
  std::string engine, variant, scenario;
  bool accuracy_control = false;  ///< the variant chooses its own steps (no asymptotic range)
  std::vector<LadderPoint> points;
};

/// How a target is reached, or why it is not.
enum class Reach {
  kInterpolated,  ///< between two points of the asymptotic range, in log-log
  kAtCoarsest,    ///< met at the range's coarsest step already: that step's cost, an upper bound
  kMeasured,      ///< accuracy-controlled variant: the cheapest measured point that meets it
  kOutsideRange,  ///< met only at a step outside the asymptotic range: that point's cost
  kNotReached,    ///< the ladder's smallest error is above it and still falling
  kBelowFloor,    ///< below the variant's floor: its error stopped falling above the target
  kDiverged,      ///< no job ran to the end: every one diverged
  kNoTiming,      ///< reached, but a point it needs has no step/ timing
  kNoResult,      ///< no job with an error (refused, crashed, not run, ...)
};

/// The word for `r` as JSON and CSV write it ("interpolated", "not_reached", ...).
std::string_view reach_name(Reach r);
/// `r` in a few words for a table cell ("not reached", "below the floor", ...).
std::string_view reach_text(Reach r);
/// True when the target has a cost (kInterpolated, kAtCoarsest, kMeasured,
/// kOutsideRange).
bool reached(Reach r);

struct TargetCost {
  double target = kNaN;  ///< rad
  Reach reach = Reach::kNoResult;
  double cost = kNaN;  ///< CPU s per simulated s
  double dt = kNaN;    ///< the step at which it is reached (interpolated like the cost)
  /// Dynamics evaluations per simulated second at that step (evaluations
  /// per step / dt); NaN when the variant reports none.
  double evaluations_per_second = kNaN;
};

/// The cost of each target on `ladder`: the rule of docs/model.md, "Cost to
/// accuracy". Pure.
std::vector<TargetCost> cost_to_accuracy(const Ladder& ladder, std::span<const double> targets);

/// 1 / (error x cost), 1/rad: the accuracy a CPU second per simulated second
/// buys; NaN unless both are finite and > 0.
double efficiency(double error, double cost);

/// One variant on one scenario: its ladder, the cost of each target, and
/// its efficiency at the scenario's own dt.
struct VariantCost {
  Ladder ladder;
  std::string step_control;  ///< "fixed", "accuracy" or "" (not built here)
  int range_points = 0;      ///< points in the asymptotic range
  double range_dt_max = kNaN, range_dt_min = kNaN;
  std::vector<TargetCost> targets;
  double evaluations_per_step = kNaN;  ///< at the scenario's dt (else any ok job's)
  double efficiency_dt = kNaN;         ///< the scenario's own dt; NaN when unknown
  double efficiency = kNaN;            ///< 1/rad at efficiency_dt
  std::string efficiency_note;         ///< why there is none ("diverged", "no timing", ...)
};

/// Every variant on every scenario of `summary` (summary.json's rows), in
/// the summary's order, the asymptotic range taken from
/// sweep::convergence_rows(summary, variants) (`variants`: the results
/// folder's record of them), the costs from `bench`'s step/ timings at each
/// job's dt. `scenario_dt` holds each scenario's own dt (for the
/// efficiency; a scenario without one gets none).
std::vector<VariantCost> cost_table(const std::vector<SummaryRow>& summary,
                                    const std::vector<VariantInfo>& variants,
                                    const BenchmarkResults& bench, std::span<const double> targets,
                                    const std::map<std::string, double>& scenario_dt);

/// Each scenario's own dt, for the efficiency: of the scenarios a sweep's
/// manifest lists (its inputs.scenarios, built-in names or files; null: no
/// manifest), and of every built-in scenario named in `summary`. A scenario
/// that cannot be read is left out (its efficiency then says so).
std::map<std::string, double> scenario_dts(const std::vector<SummaryRow>& summary,
                                           const Manifest* manifest);

/// The table as JSON: an array of objects, one per variant and scenario.
Json cost_json(const std::vector<VariantCost>& table);

/// The table as CSV rows (one per variant, scenario and target), with
/// these columns.
extern const std::vector<std::string> kCsvColumns;
Json cost_csv_rows(const std::vector<VariantCost>& table);

}  // namespace modalbench::cost
