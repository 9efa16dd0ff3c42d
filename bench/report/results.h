// What `modalbench report` reads: a sweep's results folder (manifest.json,
// summary.json, each job's metrics.json and trajectory.csv), checked as it
// is read, so that a missing or corrupt file is named and the report says
// what it lacks instead of stopping or drawing nothing.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "bench/records/manifest.h"
#include "bench/records/metrics.h"
#include "bench/records/summary.h"
#include "bench/records/variant_info.h"
#include "core/model.h"

namespace modalbench::report {

/// A job's trajectory.csv: t, the engine's state, the nonlinear reference's
/// and the eigen-solution's at the same times.
struct TrajectoryTable {
  std::vector<double> t;
  std::vector<PlanarState> engine, reference, linear;
};

/// The columns trajectory.csv has, in order.
extern const char* const kTrajectoryHeader;

/// Reads a trajectory.csv. Throws InputError naming the file, the line and
/// what is wrong with it.
TrajectoryTable read_trajectory(const std::string& path);

/// A results folder, read.
struct Results {
  std::string dir;
  /// Absent when missing or damaged (the summary then stands alone).
  std::optional<Manifest> manifest;
  std::vector<SummaryRow> summary;  ///< summary.json's rows, checked
  /// The manifest's variants, as the results describe them (none in older
  /// results, or without a readable manifest), then each external tool's
  /// whose trajectory file declared its precision, scheme or order.
  std::vector<VariantInfo> variants;
  /// What the report lacks, one sentence each, naming the file: a missing
  /// or corrupt file, a job that did not run.
  std::vector<std::string> problems;
};

/// Reads a results folder, with the external jobs `modalbench score --out`
/// wrote into it added to the summary (rows marked external, with the
/// tool's version). Throws InputError when there is nothing to
/// report: the folder does not exist, is empty, or holds neither a readable
/// summary.json nor a manifest.json to rebuild one from.
Results read_results(const std::string& dir);

/// A job's metrics.json, checked for the fields the report reads; nullopt
/// (and a sentence in `problems`) when it is missing or corrupt.
std::optional<JobMetrics> read_job_metrics(const Results& r, const SummaryRow& row,
                                           std::vector<std::string>& problems);

}  // namespace modalbench::report
