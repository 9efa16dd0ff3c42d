#include "bench/report/results.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <fmt/format.h>

#include "bench/records/metrics.h"
#include "bench/records/status.h"
#include "bench/sweep/summary.h"
#include "core/error.h"
#include "core/input_file.h"
#include "core/parse.h"

namespace modalbench::report {

namespace fs = std::filesystem;

const char* const kTrajectoryHeader =
    "t,theta,x,thetadot,xdot,theta_ref,x_ref,thetadot_ref,xdot_ref,theta_lin,x_lin,thetadot_lin,"
    "xdot_lin";

namespace {

// The message of `e` without the name of the file it starts with
// ("[2].dt holds ...: must be a positive number").
std::string without_file(const InputError& e, const std::string& path) {
  const std::string what = e.what();
  const std::string prefix = path + ": ";
  return what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what;
}

// Why an external job's files are not an external job of this sweep
// (another sweep's, or scored against other values of its scenario); "".
std::string external_problem(const Results& r, const std::string& file, const JobStatus& s) {
  if (!r.manifest) return "";  // nothing to check against: the report says so
  try {
    return external_identity_problem(file, s, r.manifest->inputs);
  } catch (const InputError& e) {
    return fmt::format("{}: cannot be checked against the sweep ({})", file, e.what());
  }
}

// Each job row checked against the job its folder stands for (the
// identity its status.json records, the manifest's matrix says which): a
// folder copied from another job's, or written before identities were, is
// damage, never that job's result.
void check_job_identities(Results& r) {
  if (!r.manifest) return;
  std::vector<sweep::Job> matrix;
  try {
    matrix = sweep::job_matrix(r.manifest->inputs);
  } catch (const InputError& e) {
    r.problems.push_back(fmt::format("{}: its jobs cannot be checked to be the sweep's ({})",
                                     (fs::path(r.dir) / "manifest.json").string(), e.what()));
    return;
  }
  for (SummaryRow& row : r.summary) {
    if (row.external || row.status == "not_run" || row.status == "damaged") continue;
    const auto job = std::find_if(matrix.begin(), matrix.end(),
                                  [&](const sweep::Job& j) { return j.folder == row.folder; });
    if (job == matrix.end()) continue;
    const std::string path = (fs::path(r.dir) / row.folder / "status.json").string();
    std::string problem;
    try {
      problem = identity_problem(path, read_status(path).identity, job->identity);
    } catch (const InputError& e) {
      problem = e.what();
    }
    if (problem.empty()) continue;
    row.status = "damaged";
    row.message = problem;
    row.measured.reset();
    r.problems.push_back(problem);
  }
}

// The external jobs `modalbench score --out` wrote into the results folder
// (a status.json marked external, in a folder the summary does not list),
// each added to the summary as a row of its own, marked external.
// What an external job's metrics.json says its trajectory file declared of
// the tool's scheme (score's variant_info), once per tool:variant; a tool
// that declares none stays undescribed, as before the header keys were read.
void describe_external(Results& r, const std::string& folder, const std::string& full) {
  if (std::any_of(r.variants.begin(), r.variants.end(),
                  [&](const VariantInfo& v) { return v.full_name() == full; })) {
    return;
  }
  try {
    const JobMetrics m = read_metrics((fs::path(r.dir) / folder / "metrics.json").string());
    const std::optional<VariantInfo>& v = m.variant_info;
    if (v && v->full_name() == full &&
        (!v->precision.empty() || !v->scheme.empty() || v->nominal_order)) {
      r.variants.push_back(*v);
    }
  } catch (const InputError&) {
    // The job's row says what is wrong with its metrics.
  }
}

void add_external_jobs(Results& r) {
  std::vector<std::string> listed;
  for (const SummaryRow& row : r.summary) listed.push_back(row.folder);
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(r.dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || name[0] == '.' || !entry.is_directory(ec)) continue;
    if (std::find(listed.begin(), listed.end(), name) != listed.end()) continue;
    names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  for (const std::string& name : names) {
    const fs::path status_path = fs::path(r.dir) / name / "status.json";
    if (!fs::exists(status_path, ec)) continue;
    JobStatus s;
    try {
      s = read_status(status_path.string());
    } catch (const InputError&) {
      continue;  // not an external job's
    }
    if (!s.external) continue;
    if (const std::string problem = external_problem(r, status_path.string(), s);
        !problem.empty()) {
      r.problems.push_back(problem + ": left out");
      continue;
    }
    if (s.engine.find(':') == std::string::npos || s.scenario.empty() || !(s.dt > 0.0)) {
      r.problems.push_back(fmt::format(
          "{}: an external job's status needs 'engine' (tool:variant), 'scenario' and a positive "
          "'dt': left out",
          status_path.string()));
      continue;
    }
    sweep::Job job;
    job.engine = s.engine;
    job.scenario_name = s.scenario;
    job.dt = s.dt;
    job.folder = name;
    SummaryRow row = sweep::summary_rows({job}, fs::path(r.dir))[0];
    row.external = true;
    row.tool_version = s.tool_version;
    describe_external(r, name, s.engine);
    r.summary.push_back(std::move(row));
  }
}

}  // namespace

TrajectoryTable read_trajectory(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(fmt::format("{}: missing", printable(path)));
  InputFile in(path, input_kinds::kTrajectory);
  const std::string& where = in.label();
  std::string line;
  if (!in.next_line(line) || line != kTrajectoryHeader) {
    throw InputError(fmt::format("{}: line 1: the header must be {}", where, kTrajectoryHeader));
  }
  TrajectoryTable t;
  double v[13];
  while (in.next_line(line)) {
    const std::size_t number = in.line_number();
    if (line.empty()) continue;
    std::size_t c = 0;
    for (std::size_t start = 0;; ++c) {
      const std::size_t comma = std::min(line.find(',', start), line.size());
      if (c == 13) {
        throw InputError(fmt::format("{}: line {}: more than 13 columns", where, number));
      }
      const std::string field = line.substr(start, comma - start);
      const std::optional<double> x = parse_number(field);
      if (!x) {
        throw InputError(fmt::format("{}: line {}, column {}: '{}' is not a number", where, number,
                                     c + 1, printable(field, 40)));
      }
      v[c] = *x;
      if (comma == line.size()) break;
      start = comma + 1;
    }
    if (++c != 13) {
      throw InputError(fmt::format("{}: line {}: {} columns, not 13", where, number, c));
    }
    if (!t.t.empty() && !(v[0] > t.t.back())) {
      throw InputError(fmt::format("{}: line {}: t = {} does not increase", where, number, v[0]));
    }
    t.t.push_back(v[0]);
    t.engine.push_back({v[1], v[2], v[3], v[4]});
    t.reference.push_back({v[5], v[6], v[7], v[8]});
    t.linear.push_back({v[9], v[10], v[11], v[12]});
  }
  if (t.t.size() < 2) throw InputError(fmt::format("{}: fewer than two rows of data", where));
  return t;
}

Results read_results(const std::string& dir) {
  Results r;
  r.dir = dir;
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw InputError(fmt::format("{}: no such folder", dir));
  if (!fs::is_directory(dir, ec)) {
    throw InputError(fmt::format("{}: is not a folder (give a sweep's results folder)", dir));
  }
  if (fs::directory_iterator(dir, ec) == fs::directory_iterator()) {
    throw InputError(fmt::format(
        "{}: is empty: not a sweep's results folder (make one with 'modalbench sweep --out {}')",
        dir, dir));
  }
  const fs::path manifest_path = fs::path(dir) / "manifest.json";
  const fs::path summary_path = fs::path(dir) / "summary.json";
  std::string manifest_problem;
  try {
    r.manifest = read_manifest(manifest_path.string());
    r.variants = r.manifest->variants;
  } catch (const InputError& e) {
    manifest_problem = without_file(e, manifest_path.string());
    r.problems.push_back(fmt::format(
        "{} (the report goes on without it: every variant's scheme and order shown as unknown)",
        e.what()));
  }

  std::string summary_problem;
  try {
    r.summary = read_summary(summary_path.string());
  } catch (const InputError& e) {
    summary_problem = without_file(e, summary_path.string());
  }
  if (summary_problem.empty()) {
    check_job_identities(r);
    add_external_jobs(r);
    return r;
  }
  if (!r.manifest) {
    throw InputError(fmt::format(
        "{}: {}, and {}: {}: not a sweep's results folder, or one too damaged to report on",
        summary_path.string(), summary_problem, manifest_path.string(), manifest_problem));
  }
  // An interrupted or damaged sweep: the manifest says which jobs there
  // were, and their folders say how each ended.
  try {
    r.summary = sweep::rebuild_summary(dir);
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: {}, and it cannot be rebuilt from {}: {}",
                                 summary_path.string(), summary_problem, manifest_path.string(),
                                 e.what()));
  }
  r.problems.push_back(fmt::format(
      "{}: {}: the summary was rebuilt from manifest.json and the job folders (run 'modalbench "
      "sweep --resume' with the same inputs to finish the sweep)",
      summary_path.string(), summary_problem));
  add_external_jobs(r);
  return r;
}

std::optional<JobMetrics> read_job_metrics(const Results& r, const SummaryRow& row,
                                           std::vector<std::string>& problems) {
  const fs::path path = fs::path(r.dir) / row.folder / "metrics.json";
  try {
    return modalbench::read_metrics(path.string());
  } catch (const InputError& e) {
    problems.push_back(e.what());
    return std::nullopt;
  }
}

}  // namespace modalbench::report
