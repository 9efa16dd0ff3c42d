// Two runs compared: the accuracy of every job present in both sweeps'
// results folders (errors, energy, measured frequencies and damping,
// constraint drift, observed orders), the jobs present in one only, the
// status changes, and (with both runs' modalbench-bench JSONs) the time per
// step; the versions and settings of both side by side. One comparison
// serves `modalbench compare` (its table, compare.md, compare.json and exit
// code) and the report's "What changed" section; the comparison's types
// and compare.json are bench/records/compare.h's.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bench/records/compare.h"
#include "bench/records/json.h"

namespace modalbench::compare {

struct Options {
  std::string before, after;              ///< results folders of two sweeps
  std::string bench_before, bench_after;  ///< modalbench-bench JSONs, both or neither
  /// Two variants compared ("mujoco:euler" in `before`, "mujoco3:euler" in
  /// `after`; the folders may be the same), both or neither; neither: every
  /// variant of each run against itself in the other.
  std::string variant_before, variant_after;
  double tolerance = 1e-6;  ///< relative
};

/// The size of a change, |log10(|after| / |before|)| (decades): symmetric
/// in getting larger and smaller; infinite for a value lost, gained, or
/// changed from or to 0; 0 when unchanged.
double change_decades(double before, double after);

/// Compares the runs. Throws InputError naming the folder or file: a folder
/// that does not exist or is not a results folder (no manifest.json nor
/// summary.json), a damaged manifest or summary, one benchmark JSON without
/// the other, a tolerance that is not a number >= 0, one variant without the
/// other, a variant with no job in its folder (naming the folder's variants).
Comparison compare_runs(const Options& o);

/// compare.md: the same as Markdown, every changed metric listed.
std::string comparison_markdown(const Comparison& c);

/// What `modalbench compare` prints: the versions and settings that differ,
/// the counts, the status changes, the jobs in one run only, the `limit`
/// largest accuracy changes (0: all) and timing changes, and the verdict.
std::string comparison_text(const Comparison& c, std::size_t limit);

/// A number as the tables show it: 4 significant digits, "-" for NaN.
std::string format_number(double v);
/// A relative change: "+12.3%", "-1.2e-05%", "+inf", "-".
std::string format_relative(double v);

}  // namespace modalbench::compare
