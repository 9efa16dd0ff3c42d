// What a scored trajectory becomes: its metrics.json, and its files in a
// folder of its own or as an external job of a sweep's results folder.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <system_error>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/common/folder_lock.h"
#include "bench/common/output_file.h"
#include "bench/records/job_identity.h"
#include "bench/records/manifest.h"
#include "bench/records/status.h"
#include "bench/run/run_files.h"
#include "bench/score/score.h"
#include "core/error.h"
#include "core/parse.h"

namespace modalbench::score {

namespace fs = std::filesystem;

Json scored_metrics_json(const Scored& s) {
  JobMetrics m = job_metrics(s.result);
  m.wall_seconds.reset();
  m.ns_per_step.reset();
  m.truncated = s.truncated;
  if (s.truncated) m.truncated_at = s.result.trajectory.t.back();
  m.external = ExternalSource{
      s.tool,         s.variant, s.tool_version, s.file, static_cast<std::int64_t>(s.rows),
      s.sample_every, s.header};
  // What a trajectory file says of its tool and its scheme; the rest is
  // unknown.
  VariantInfo v;
  v.engine = s.tool;
  v.variant = s.variant;
  v.engine_version = s.tool_version;
  v.precision = s.precision;
  v.scheme = s.scheme;
  v.nominal_order = s.nominal_order;
  // A nominal order is that of a fixed-step scheme at the file's dt
  // (docs/results-format.md): the convergence fit takes it as such.
  if (s.nominal_order) v.accuracy = 0.0;
  m.variant_info = std::move(v);
  return to_json(m);
}

std::string external_folder_name(const Scored& s) {
  return fmt::format("external-{}-{}__{}__dt{}", s.tool, s.variant, s.result.scenario.name,
                     s.result.dt);
}

namespace {

// Whether the scored trajectory may go into the sweep of `inputs` as
// `target`: its scenario has the values of the sweep's scenario of that
// name, and `target`, if it exists, is an earlier external job of the same
// tool, variant, scenario and dt (a native job's folder, or another tool's,
// is never replaced; the tool's name is never an engine's, name_tool). Throws InputError otherwise.
void check_external_job(const Scored& s, const SweepInputs& inputs, const std::string& dir,
                        const fs::path& target) {
  const std::string name = s.tool + ":" + s.variant;
  if (const std::string m = scenario_mismatch(s.result.scenario, inputs); !m.empty()) {
    throw InputError(
        fmt::format("--out {}: {}: scored against {}: not filed under the sweep's "
                    "'{}'; score it into a folder of its own",
                    printable(dir), printable(s.file), m, s.result.scenario.name));
  }
  // Only a job the sweep has a row for: its scenarios at its time steps.
  const std::string& scenario = s.result.scenario.name;
  const std::optional<std::vector<double>> dts = sweep_dts(inputs, scenario);
  if (!dts) {
    throw InputError(fmt::format(
        "--out {}: {}: scenario '{}' is not one this sweep ran ({}): score it into a folder "
        "of its own",
        printable(dir), printable(s.file), scenario, fmt::join(inputs.scenarios, ", ")));
  }
  if (std::none_of(dts->begin(), dts->end(),
                   [&](double d) { return std::abs(d - s.result.dt) <= 1e-9 * d; })) {
    throw InputError(fmt::format(
        "--out {}: {}: dt {} s is not one this sweep ran '{}' at ({} s): score it into a "
        "folder of its own",
        printable(dir), printable(s.file), s.result.dt, scenario, fmt::join(*dts, ", ")));
  }
  std::error_code ec;
  if (!fs::exists(target, ec)) return;
  std::optional<JobStatus> earlier;
  try {
    earlier = read_status((target / "status.json").string());
  } catch (const InputError&) {
    // No status of its shape: not an external job either.
  }
  if (!earlier || !earlier->external || earlier->engine != name ||
      earlier->scenario != s.result.scenario.name || earlier->dt != s.result.dt) {
    throw InputError(fmt::format(
        "--out {}: {} exists and is not an earlier external job of {} on '{}' at dt {}: it is "
        "not replaced",
        printable(dir), target.filename().string(), printable(name), s.result.scenario.name,
        s.result.dt));
  }
}

}  // namespace

std::string write_scored(const Scored& s, const Json& metrics, const std::string& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw InputError(fmt::format("--out {}: is not a folder", printable(dir)));
  }
  const std::int64_t rows = static_cast<std::int64_t>(s.result.trajectory.t.size());
  if (!fs::exists(fs::path(dir) / "manifest.json", ec)) {
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) {
      throw InputError(fmt::format("--out {}: cannot make this folder ({})", printable(dir),
                                   ec ? ec.message() : "a file is in the way"));
    }
    write_run_files(s.result, metrics, dir, std::max<std::int64_t>(1, (rows + 9999) / 10000), 0);
    return dir;
  }
  // A sweep's results folder: an external job beside the sweep's, with the
  // sweep's trajectory rows and digits, written by one writer at a time.
  const FolderLock lock(dir, "score --out");
  const SweepInputs inputs = read_manifest((fs::path(dir) / "manifest.json").string()).inputs;
  const fs::path target = fs::path(dir) / external_folder_name(s);
  check_external_job(s, inputs, dir, target);
  StagingFolder staging(target, "scoring");
  const std::int64_t row_every = std::max<std::int64_t>(1, rows / (inputs.trajectory_rows - 1));
  write_run_files(s.result, metrics, staging.path().string(), row_every, inputs.trajectory_digits);
  JobStatus status;
  status.engine = s.tool + ":" + s.variant;
  status.scenario = s.result.scenario.name;
  status.dt = s.result.dt;
  status.folder = target.filename().string();
  status.exit_code = 0;
  status.message = s.status == "ok" ? "" : s.status_text;
  status.status = s.status;
  status.external = true;
  status.tool = s.tool;
  status.tool_version = s.tool_version;
  status.file = s.file;
  status.identity = JobIdentity{status.engine,
                                status.scenario,
                                scenario_digest(s.result.scenario),
                                s.result.dt,
                                s.result.scenario.duration,
                                s.sample_every * row_every,
                                sweep_digest(inputs)};
  write_json((staging.path() / "status.json").string(), to_json(status));
  staging.replace();  // an earlier external job check_external_job allowed
  return target.string();
}

}  // namespace modalbench::score
