#include "bench/sweep/summary.h"

#include <algorithm>
#include <optional>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/common/build_info.h"
#include "bench/common/folder_lock.h"
#include "bench/common/process.h"
#include "bench/records/metrics.h"
#include "bench/records/status.h"
#include "bench/sweep/convergence.h"
#include "core/error.h"
#include "core/input_file.h"

namespace modalbench::sweep {

namespace fs = std::filesystem;

namespace {

// A job's folder, read with every file's shape checked.
struct JobFiles {
  std::optional<JobStatus> status;               ///< status.json, if whole
  std::optional<SummaryRow::Measured> measured;  ///< from metrics.json, if whole
  std::string problem;                           ///< what is missing or damaged, naming the file
};

// Whether trajectory.csv is whole: its header, and a last line that ends.
// Only its first and last bytes are read (input_file.h refuses a FIFO or a
// device in its place without waiting on it).
std::string trajectory_problem(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return fmt::format("{}: is missing", path.string());
  InputFile in(path.string(), input_kinds::kTrajectory);
  constexpr std::string_view kStart = "t,theta,x,";
  if (!in.head(kStart.size()).starts_with(kStart)) {
    return fmt::format("{}: has no trajectory header", path.string());
  }
  if (in.tail(1) != "\n") return fmt::format("{}: is cut short", path.string());
  return "";
}

JobFiles read_job(const fs::path& dir) {
  JobFiles f;
  const fs::path status_path = dir / "status.json";
  std::error_code ec;
  if (!fs::exists(status_path, ec)) return f;
  try {
    f.status = read_status(status_path.string());
    const std::string& status = f.status->status;
    if (status == "ok" || status == "diverged" || status == "truncated") {
      f.measured = summary_fields(read_metrics((dir / "metrics.json").string()));
      f.problem = trajectory_problem(dir / "trajectory.csv");
    }
  } catch (const InputError& e) {
    f.problem = e.what();
  }
  return f;
}

// The job's files checked against the job they stand for (its status.json's
// identity): a folder copied from another job or left by another sweep is
// damage, never that job's result.
JobFiles read_job_of(const fs::path& dir, const Job& job) {
  JobFiles f = read_job(dir);
  if (f.problem.empty() && f.status && !job.identity.engine.empty()) {
    f.problem = identity_problem((dir / "status.json").string(), f.status->identity, job.identity);
  }
  return f;
}

}  // namespace

bool job_done(const fs::path& dir, const Job& job, std::string& why) {
  const JobFiles f = read_job_of(dir, job);
  if (!f.problem.empty()) {
    why = f.problem;
    return false;
  }
  if (!f.status) {
    why = "not run";
    return false;
  }
  if (f.status->status == "failed") {
    why = fmt::format("failed: {}", f.status->message);
    return false;
  }
  return true;
}

std::vector<SummaryRow> summary_rows(const std::vector<Job>& jobs, const fs::path& out) {
  std::vector<SummaryRow> rows;
  for (const Job& job : jobs) {
    SummaryRow row;
    row.engine = job.engine.substr(0, job.engine.find(':'));
    row.variant = job.engine.substr(job.engine.find(':') + 1);
    row.scenario = job.scenario_name;
    row.dt = job.dt;
    row.folder = job.folder;
    const JobFiles f = read_job_of(out / job.folder, job);
    if (!f.problem.empty()) {
      // Never a row marked ok without its results: the damage is the result
      // (and --resume runs the job again).
      row.status = "damaged";
      row.message = f.problem;
    } else if (f.status) {
      row.status = f.status->status;
      row.message = f.status->message;
      row.signal = f.status->signal;
      row.measured = f.measured;
    } else {
      row.status = "not_run";
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

// summary.csv, summary.json and convergence.csv of the jobs.
void write_summary(const std::vector<Job>& jobs, const fs::path& out,
                   const std::vector<VariantInfo>& variants) {
  const std::vector<SummaryRow> rows = summary_rows(jobs, out);
  write_summary_files(rows, out.string());
  write_convergence_csv(convergence_rows(rows, variants), (out / "convergence.csv").string());
}

Provenance this_build() {
  return {build_info::kModalbenchVersion, build_info::kGitCommit, build_info::kCompiler,
          build_info::kBuildType,         build_info::kCxxFlags,  cpu_model(),
          utc_now("%Y-%m-%dT%H:%M:%SZ")};
}

Manifest manifest(const Spec& spec, const std::string& shard, std::vector<EngineEntry> engines,
                  std::vector<VariantInfo> variants) {
  Manifest m;
  m.provenance = this_build();
  m.inputs = spec;
  m.shard = shard;
  m.engines = std::move(engines);
  m.variants = std::move(variants);
  return m;
}

// Checks the results folder before any job starts.
void check_results_folder(const fs::path& out, const Spec& spec, const std::string& shard,
                          bool resume) {
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (!fs::is_directory(out, ec)) {
    throw InputError(fmt::format("--out {}: is not a folder", out.string()));
  }
  if (!fs::exists(out / "manifest.json", ec)) {
    if (!empty_but_lock(out)) {
      throw InputError(fmt::format(
          "--out {}: holds files but no sweep's manifest.json: choose an empty or new folder",
          out.string()));
    }
    return;
  }
  const Manifest m = read_manifest(out / "manifest.json");  // damaged: named, never trusted
  const bool same = to_json(m.inputs) == to_json(spec) && m.shard == shard;
  if (!same) {
    throw InputError(fmt::format(
        "--out {}: holds another sweep's results (its manifest.json has other inputs or another "
        "shard): choose another folder",
        out.string()));
  }
  if (!resume) {
    throw InputError(fmt::format(
        "--out {}: holds this sweep's results already: add --resume to run what is missing, or "
        "choose another folder",
        out.string()));
  }
}

std::vector<SummaryRow> rebuild_summary(const std::string& results_dir) {
  const Manifest m = read_manifest(fs::path(results_dir) / "manifest.json");
  return summary_rows(job_matrix(m.inputs), fs::path(results_dir));
}

}  // namespace modalbench::sweep
