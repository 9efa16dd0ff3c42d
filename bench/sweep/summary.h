// A sweep's results folder: its manifest.json, each job's row in
// summary.json and summary.csv, and convergence.csv, built from the job
// folders as they are on disk.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "bench/records/json.h"
#include "bench/records/manifest.h"
#include "bench/records/summary.h"
#include "bench/records/variant_info.h"
#include "bench/sweep/spec.h"

namespace modalbench::sweep {

/// One row per job of `jobs`, read from its folder under `out`: its status
/// ("not_run" without a status.json) and, when it has a metrics.json, the
/// errors, energy drift, measured frequencies, cost and engine version;
/// "damaged" when its files are not whole or not the job's (a job with an
/// identity: its status.json must record it).
std::vector<SummaryRow> summary_rows(const std::vector<Job>& jobs,
                                     const std::filesystem::path& out);

/// summary.csv, summary.json and convergence.csv of `jobs`, written whole
/// into `out`; `variants` (the manifest's) give each its nominal order.
void write_summary(const std::vector<Job>& jobs, const std::filesystem::path& out,
                   const std::vector<VariantInfo>& variants);

using modalbench::Manifest;
using modalbench::read_manifest;

/// summary.json's rows rebuilt from a results folder's job folders, for the
/// sweep its manifest.json describes. Throws InputError when the manifest
/// is unreadable or its inputs do not resolve.
std::vector<SummaryRow> rebuild_summary(const std::string& results_dir);

/// Whether the job folder `dir` holds a finished job whose files are whole
/// and are `job`'s: a status.json of its shape recording `job.identity`,
/// and for a job that ran to the end (ok, diverged) a metrics.json of its
/// shape and a complete trajectory.csv. A job that failed (exit 1: the
/// harness, not the engine, as on a full disk) is not done. Otherwise `why`
/// says what is missing or damaged (another job's identity, or none: both
/// named).
bool job_done(const std::filesystem::path& dir, const Job& job, std::string& why);

/// What the results of this binary depend on: its version, commit,
/// compiler and flags, and the machine's CPU and the date now.
Provenance this_build();

/// manifest.json of a sweep: the inputs, the shard ("" for none), the
/// engines, the variants, and this build's provenance.
Manifest manifest(const Spec& spec, const std::string& shard, std::vector<EngineEntry> engines,
                  std::vector<VariantInfo> variants);

/// Checks the results folder before any job starts: absent, empty, or this
/// sweep's own with `resume`. Throws InputError otherwise.
void check_results_folder(const std::filesystem::path& out, const Spec& spec,
                          const std::string& shard, bool resume);

}  // namespace modalbench::sweep
