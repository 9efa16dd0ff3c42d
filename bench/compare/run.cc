// Reading a results folder for the comparison: the manifest, the summary's
// rows, and each job's metrics and parameters.
#include <filesystem>
#include <map>

#include <fmt/format.h>

#include "bench/compare/internal.h"
#include "bench/sweep/spec.h"
#include "bench/sweep/summary.h"
#include "core/error.h"

namespace modalbench::compare::detail {

namespace fs = std::filesystem;

namespace {

// The summary's rows, checked for the fields the comparison matches on.
void check_summary(const Json& rows, const std::string& file) {
  const JsonField s(rows, file);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const JsonField row = s.element(i);
    row["engine"].string();
    row["variant"].string();
    row["scenario"].string();
    row["status"].string();
    row["folder"].string();
    row["dt"].positive();
  }
}

}  // namespace

Run read_run(const std::string& dir, const char* which, std::vector<std::string>& problems) {
  Run run;
  run.dir = dir;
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
    sweep::Manifest m = sweep::read_manifest(path / "manifest.json");
    run.manifest = to_json(m);
    run.variants = std::move(m.variants);
  }
  const std::string summary_file = (path / "summary.json").string();
  if (has_summary) {
    run.summary = read_json_file(summary_file);
    check_summary(run.summary, summary_file);
  } else {
    // An interrupted sweep: the rows rebuilt from the job folders.
    run.summary = to_json(sweep::rebuild_summary(dir));
    problems.push_back(
        fmt::format("{}: is missing; its rows were rebuilt from the job folders", summary_file));
  }
  // Each job's parameters: from its metrics.json, else from the manifest's
  // matrix (a job that did not run has no metrics).
  std::map<std::string, Json> from_matrix;
  if (has_manifest) {
    try {
      for (const sweep::Job& job : sweep::job_matrix(read_sweep_inputs(
               JsonField(run.manifest["inputs"], (path / "manifest.json").string())))) {
        from_matrix[job.folder] = {{"parameters", parameters_json(job.resolved)},
                                   {"duration", job.resolved.duration}};
      }
    } catch (const InputError&) {
      // A scenario file no longer where the sweep found it: only the jobs
      // with metrics have parameters then.
    }
  }
  for (const Json& row : run.summary) {
    const std::string folder = row["folder"].get<std::string>();
    const std::string status = row["status"].get<std::string>();
    if (status == "ok" || status == "diverged") {
      const std::string file = (path / folder / "metrics.json").string();
      try {
        const Json m = read_json_file(file);
        const JsonField f(m, file);
        if (!f["parameters"].json().is_object()) f["parameters"].fail("an object");
        f["duration"].positive();
        run.parameters[folder] = {{"parameters", m["parameters"]}, {"duration", m["duration"]}};
        run.metrics[folder] = m;
      } catch (const InputError& e) {
        problems.push_back(fmt::format("{} (its job's metrics are not compared)", e.what()));
      }
    }
    if (run.parameters.count(folder) == 0 && from_matrix.count(folder) > 0) {
      run.parameters[folder] = from_matrix[folder];
    }
  }
  return run;
}

JobId job_id(const Json& row) {
  return {row["engine"].get<std::string>(), row["variant"].get<std::string>(),
          row["scenario"].get<std::string>(), row["dt"].get<double>()};
}

std::string variant_of(const JobId& j) { return j.engine + ":" + j.variant; }

}  // namespace modalbench::compare::detail
