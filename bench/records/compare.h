// compare.json (docs/compare.md): two runs compared, every metric of every
// job in both, the status changes, the jobs in one run only, the time per
// step, and the versions and settings side by side. `modalbench compare`
// writes it; the comparison's types are those bench/compare fills and the
// report shows.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "bench/records/json.h"

namespace modalbench {

/// compare.json's `format_version`: raised when a field is renamed, removed
/// or changes its meaning, not when one is added.
inline constexpr int kCompareFormatVersion = 1;

namespace compare {

/// How one metric changed, judged by what makes it worse.
enum class Verdict {
  kSame,    ///< within the tolerance
  kBetter,  ///< beyond the tolerance, in the good direction
  kWorse,   ///< beyond the tolerance, in the bad direction: `compare` exits 1
  kChanged  ///< beyond the tolerance, a metric reported but never judged
};
const char* verdict_name(Verdict v);

/// A job of a sweep, as the comparison matches it.
struct JobId {
  std::string engine, variant, scenario;
  double dt = 0.0;            ///< NaN for an observed order (a variant on a scenario, every dt)
  std::string label() const;  ///< "ode:quickstep paper dt 0.001"
};

/// One metric of a job in both runs.
struct MetricChange {
  JobId job;
  std::string metric;  ///< "errors.vs_nonlinear.rms.theta", "observed_order", ...
  std::string unit;    ///< "rad", "rad/s", "" (a ratio, an order)
  /// The values compared; NaN where a run has none (a fit that failed).
  double before = 0.0, after = 0.0;
  double change = 0.0;    ///< after - before
  double relative = 0.0;  ///< change / |before|; +-inf from 0; NaN when either is missing
  double decades = 0.0;   ///< change_decades(before, after): what the lists are sorted by
  Verdict verdict = Verdict::kSame;
};

/// A job whose status differs between the runs.
struct StatusChange {
  JobId job;
  std::string before, after;            ///< "ok", "diverged", "crashed", ...
  Verdict verdict = Verdict::kChanged;  ///< worse: was ok; better: is ok
};

/// A job in one run only.
struct OnlyJob {
  JobId job;
  std::string run;  ///< "before" or "after"
  std::string status;
  std::string why;  ///< "not in the other run's matrix", "its parameters differ: k"
};

/// The time per step of one benchmark in both runs (the median over its
/// repetitions, as `modalbench timing` shows it): reported, never judged.
struct TimingChange {
  std::string name;  ///< "step/ode:quickstep/paper/dt=0.001"
  double before_ns = 0.0, after_ns = 0.0;
  double change_ns = 0.0, relative = 0.0;
  std::string error;  ///< a benchmark that reported an error in either run
};

/// One thing that may differ between the runs, side by side.
struct SideBySide {
  std::string what;  ///< "git_commit", "ode engine_version", "ode:quickstep iterations"
  std::string before, after;
  bool differs() const { return before != after; }
};

struct Comparison {
  std::string before_dir, after_dir;
  std::string bench_before, bench_after;  ///< "" when not given
  /// `compare --variants`: the variant of each run compared ("mujoco:euler",
  /// "mujoco3:euler"), its jobs matched by scenario and dt and each named by
  /// the before variant; "" when every variant is compared with itself.
  std::string variant_before, variant_after;
  double tolerance = 1e-6;
  std::vector<SideBySide> versions;  ///< modalbench, build, machine, engines, benchmark context
  /// Per variant in both runs: its engine options (as given) and every
  /// engine_info setting that differs between matched jobs.
  std::vector<SideBySide> settings;
  std::size_t matched = 0;            ///< jobs in both
  std::vector<MetricChange> metrics;  ///< every metric of every matched job, largest decades first
  std::vector<StatusChange> statuses;
  std::vector<OnlyJob> only;
  std::vector<TimingChange> timing;  ///< largest change first
  /// What was left out and why: an observed order fitted over other time
  /// steps in one run than in the other is not compared.
  std::vector<std::string> notes;
  /// Files that could not be read (a job's damaged metrics.json), naming each:
  /// that job's metrics are not compared.
  std::vector<std::string> problems;

  std::size_t count(Verdict v) const;  ///< metrics and statuses with that verdict
  /// Whether any accuracy metric or status got worse beyond the tolerance.
  bool worse() const { return count(Verdict::kWorse) > 0; }
};

}  // namespace compare

/// compare.json's object of `c` (docs/compare.md describes every field):
/// NaN as null, infinities as "inf" and "-inf".
Json to_json(const compare::Comparison& c);

/// Reads a compare.json. Throws InputError naming the file and the field
/// when it is missing, not JSON, or of another shape, and when what it
/// derives (its counts, `worse`, each side by side's `differs`) disagrees
/// with its lists.
compare::Comparison read_comparison(const std::string& path);

/// Reads the object `j` of a compare.json (`file` names it in errors).
compare::Comparison comparison_from_json(const Json& j, const std::string& file);

}  // namespace modalbench
