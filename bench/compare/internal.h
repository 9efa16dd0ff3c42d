// The steps compare_runs is made of, shared by the files of bench/compare
// and kept out of compare.h so that its readers see only the comparison.
#pragma once

#include <cstddef>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "bench/compare/compare.h"
#include "bench/records/benchmark_results.h"
#include "bench/records/manifest.h"
#include "bench/records/metrics.h"
#include "bench/records/summary.h"
#include "bench/records/variant_info.h"

namespace modalbench::compare::detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Which way a metric gets worse.
enum class Better {
  kSmaller,     // an error, a drift: larger is worse
  kSmallerAbs,  // a signed deviation from the exact value: further from 0 is worse
  kLarger,      // an observed order, the time of divergence: lower is worse
  kNotJudged,   // reported, never judged (the distance from the linear model)
};

// What a job simulated: two jobs compare only when these are the same.
struct JobSystem {
  Parameters parameters;
  InitialConditions initial;
  double duration = 0.0;
};

// A results folder, read (run.cc).
struct Run {
  std::string dir;
  // compare --variants: the one variant of this run compared (its rows are
  // the only ones read); "" for every variant.
  std::string variant;
  std::optional<Manifest> manifest;           // none when there is none
  std::vector<VariantInfo> variants;          // as the manifest records them
  std::vector<SummaryRow> summary;            // rows
  std::map<std::string, JobMetrics> metrics;  // by job folder, for the jobs that ran to the end
  std::map<std::string, JobSystem> systems;   // by job folder
};

// Reads the results folder `dir` (`which` names it in errors), only the
// rows of `variant` when one is given. A damaged or missing file is an
// InputError naming it, and so is a variant with no job there; a missing
// summary.json (a killed sweep) is rebuilt from the job folders and listed
// in `problems`.
Run read_run(const std::string& dir, const char* which, std::vector<std::string>& problems,
             const std::string& variant = "");

// The name `after` gives the variant `before` calls `variant`: itself,
// unless two variants are compared.
inline std::string after_variant(const Run& after, const std::string& variant) {
  return after.variant.empty() ? variant : after.variant;
}

// A text as the tables show it: "-" for none.
inline std::string text_of(const std::optional<std::string>& v) { return v ? *v : "-"; }

// engine_info's value of `key`, none when the job does not record it.
std::optional<std::string> info_of(const JobMetrics& m, const std::string& key);

JobId job_id(const SummaryRow& row);
std::string variant_of(const JobId& j);

// A summary row of each run for one job.
using JobPair = std::pair<const SummaryRow*, const SummaryRow*>;

// The jobs of both runs matched by variant, scenario, dt and parameters
// (match.cc); the jobs in one run only go to c.only.
std::vector<JobPair> match_jobs(Comparison& c, const Run& before, const Run& after);

// change / |before|; +-inf from 0; NaN when either is missing (judge.cc).
double relative_change(double before, double after);

// Each matched job's status, metrics and engine_info settings (judge.cc).
void compare_jobs(Comparison& c, const Run& before, const Run& after,
                  const std::vector<JobPair>& pairs, double tol);

// The observed orders of both runs' convergence rows, each judged only when
// every job it is fitted on was matched (judge.cc; after match_jobs).
void compare_orders(Comparison& c, const Run& before, const Run& after, double tol);

// c.metrics sorted largest change first (judge.cc).
void sort_metrics(Comparison& c);

// The engine_info settings already listed: (variant, key, before, after).
using SeenSettings = std::set<std::tuple<std::string, std::string, std::string, std::string>>;

// The engine_info settings that differ between two matched jobs' metrics,
// each listed once per variant (settings.cc).
void compare_engine_info(Comparison& c, const JobId& id, const JobMetrics& before,
                         const JobMetrics& after, SeenSettings& seen);

// The versions of both runs side by side (settings.cc).
void compare_versions(Comparison& c, const Run& before, const Run& after);

// The engine options each run gave the matched variants, placed first in
// c.settings (settings.cc).
void compare_engine_options(Comparison& c, const Run& before, const Run& after,
                            const std::vector<JobPair>& pairs);

// The benchmarks' context side by side, after the versions (timing.cc).
void compare_benchmark_context(Comparison& c, const BenchmarkResults& before,
                               const BenchmarkResults& after);

// The time per step of every step benchmark in both, never judged (timing.cc).
void compare_timing(Comparison& c, const BenchmarkResults& before, const BenchmarkResults& after);

}  // namespace modalbench::compare::detail
