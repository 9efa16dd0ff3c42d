// Reading a results folder for the comparison: the manifest, the summary's
// rows, and each job's metrics and parameters.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/compare/internal.h"
#include "bench/sweep/spec.h"
#include "bench/sweep/summary.h"
#include "core/error.h"

namespace modalbench::compare::detail {

namespace fs = std::filesystem;

namespace {

// A job's metrics, checked for what the comparison matches jobs on: a
// duration, which the record leaves unknown where a file lacks it.
JobMetrics read_job_metrics(const std::string& file) {
  JobMetrics m = read_metrics(file);
  if (!(m.duration > 0.0) || !std::isfinite(m.duration)) {
    throw InputError(fmt::format("{}: duration holds {}: must be a positive number", file,
                                 std::isnan(m.duration) ? "null" : fmt::format("{}", m.duration)));
  }
  return m;
}

// The rows of run.variant only; an InputError naming the folder and the
// variants it has when it has none of it.
void keep_variant(Run& run, const char* which) {
  std::vector<std::string> names;
  std::vector<SummaryRow> kept;
  for (SummaryRow& row : run.summary) {
    const std::string name = row.engine + ":" + row.variant;
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    if (name == run.variant) kept.push_back(std::move(row));
  }
  if (kept.empty()) {
    throw InputError(fmt::format(
        "--variants {}: {} {} has no job of it (its variants: {})", run.variant, which, run.dir,
        names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", "))));
  }
  run.summary = std::move(kept);
}

}  // namespace

Run read_run(const std::string& dir, const char* which, std::vector<std::string>& problems,
             const std::string& variant) {
  Run run;
  run.dir = dir;
  run.variant = variant;
  const fs::path path(dir);
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw InputError(
        fmt::format("{} {}: does not exist (give a results folder of modalbench "
                    "sweep)",
                    which, dir));
  }
  if (!fs::is_directory(path, ec)) {
    throw InputError(
        fmt::format("{} {}: is not a folder (give a results folder of modalbench "
                    "sweep)",
                    which, dir));
  }
  const bool has_manifest = fs::exists(path / "manifest.json", ec);
  const bool has_summary = fs::exists(path / "summary.json", ec);
  if (!has_manifest && !has_summary) {
    throw InputError(fmt::format(
        "{} {}: is not a results folder: it holds neither manifest.json nor summary.json (give a "
        "folder modalbench sweep --out wrote)",
        which, dir));
  }
  if (has_manifest) {
    run.manifest = read_manifest((path / "manifest.json").string());
    run.variants = run.manifest->variants;
  }
  const std::string summary_file = (path / "summary.json").string();
  if (has_summary) {
    run.summary = read_summary(summary_file);
  } else {
    // An interrupted sweep: the rows rebuilt from the job folders.
    run.summary = sweep::rebuild_summary(dir);
    problems.push_back(
        fmt::format("{}: is missing; its rows were rebuilt from the job folders", summary_file));
  }
  if (!variant.empty()) keep_variant(run, which);
  // Each job's system: from its metrics.json, else from the manifest's
  // matrix (a job that did not run has no metrics).
  std::map<std::string, JobSystem> from_matrix;
  if (run.manifest) {
    try {
      for (const sweep::Job& job : sweep::job_matrix(run.manifest->inputs)) {
        from_matrix[job.folder] = {job.resolved.parameters, job.resolved.initial,
                                   job.resolved.duration};
      }
    } catch (const InputError&) {
      // A scenario file no longer where the sweep found it: only the jobs
      // with metrics have parameters then.
    }
  }
  for (const SummaryRow& row : run.summary) {
    if (row.status == "ok" || row.status == "diverged") {
      const std::string file = (path / row.folder / "metrics.json").string();
      // The summary says the job ran: its metrics missing or damaged is a
      // damaged run, never a job quietly left out of the verdict.
      try {
        JobMetrics m = read_job_metrics(file);
        run.systems[row.folder] = {m.parameters, m.initial, m.duration};
        run.metrics[row.folder] = std::move(m);
      } catch (const InputError& e) {
        throw InputError(fmt::format(
            "{} {}: {} (the summary says the job is {}; run it again with modalbench sweep "
            "--resume)",
            which, dir, e.what(), row.status));
      }
    }
    if (run.systems.count(row.folder) == 0 && from_matrix.count(row.folder) > 0) {
      run.systems[row.folder] = from_matrix[row.folder];
    }
  }
  return run;
}

JobId job_id(const SummaryRow& row) { return {row.engine, row.variant, row.scenario, row.dt}; }

std::optional<std::string> info_of(const JobMetrics& m, const std::string& key) {
  for (const auto& [name, value] : m.engine_info) {
    if (name == key) return value;
  }
  return std::nullopt;
}

std::string variant_of(const JobId& j) { return j.engine + ":" + j.variant; }

}  // namespace modalbench::compare::detail
