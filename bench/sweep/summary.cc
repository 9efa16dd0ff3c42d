#include "bench/sweep/summary.h"

#include <fmt/format.h>

#include "bench/common/build_info.h"
#include "bench/common/process.h"
#include "bench/sweep/convergence.h"
#include "core/error.h"
#include "engines/registry.h"

namespace modalbench::sweep {

namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kSummaryColumns = {"engine",
                                                  "variant",
                                                  "scenario",
                                                  "dt",
                                                  "status",
                                                  "steps",
                                                  "wall_seconds",
                                                  "ns_per_step",
                                                  "rms_theta_vs_nonlinear",
                                                  "rms_theta_vs_nonlinear_normalized",
                                                  "rms_x_vs_nonlinear",
                                                  "rms_theta_vs_linear",
                                                  "energy_drift_final",
                                                  "energy_drift_max_abs",
                                                  "measured_omega_1",
                                                  "measured_omega_2",
                                                  "reference_omega_1",
                                                  "reference_omega_2",
                                                  "diverged_at",
                                                  "signal",
                                                  "message",
                                                  "folder"};

}  // namespace

Json summary_rows(const std::vector<Job>& jobs, const fs::path& out) {
  Json rows = Json::array();
  for (const Job& job : jobs) {
    Json row = {{"engine", job.engine.substr(0, job.engine.find(':'))},
                {"variant", job.engine.substr(job.engine.find(':') + 1)},
                {"scenario", job.scenario_name},
                {"dt", job.dt},
                {"folder", job.folder}};
    const auto status = read_json((out / job.folder / "status.json").string());
    row["status"] = status ? (*status)["status"] : Json("not_run");
    row["message"] = status ? (*status)["message"] : Json("");
    row["signal"] = status ? (*status)["signal"] : Json(nullptr);
    const auto m = read_json((out / job.folder / "metrics.json").string());
    if (status && m) {
      const Json& n = (*m)["errors"]["vs_nonlinear"];
      row["steps"] = (*m)["steps"];
      row["wall_seconds"] = (*m)["wall_seconds"];
      row["ns_per_step"] = (*m)["ns_per_step"];
      row["diverged_at"] = (*m)["diverged_at"];
      row["rms_theta_vs_nonlinear"] = n["rms"]["theta"];
      row["rms_theta_vs_nonlinear_normalized"] = n["rms_normalized"]["theta"];
      row["rms_x_vs_nonlinear"] = n["rms"]["x"];
      row["rms_theta_vs_linear"] = (*m)["errors"]["vs_linear"]["rms"]["theta"];
      row["energy_drift_final"] = (*m)["energy_drift"]["final"];
      row["energy_drift_max_abs"] = (*m)["energy_drift"]["max_abs"];
      row["measured_omega_1"] = (*m)["measured_omega_rad_s"][0];
      row["measured_omega_2"] = (*m)["measured_omega_rad_s"][1];
      row["reference_omega_1"] = (*m)["reference_omega_rad_s"][0];
      row["reference_omega_2"] = (*m)["reference_omega_rad_s"][1];
      row["engine_version"] = (*m)["engine_info"].value("engine_version", "");
    }
    rows.push_back(row);
  }
  return rows;
}

// summary.csv, summary.json and convergence.csv of the jobs.
void write_summary(const std::vector<Job>& jobs, const fs::path& out) {
  const Json rows = summary_rows(jobs, out);
  write_json((out / "summary.json").string(), rows);
  write_csv((out / "summary.csv").string(), kSummaryColumns, rows);
  write_csv((out / "convergence.csv").string(),
            {"engine", "variant", "scenario", "nominal_order", "step_control", "observed_order",
             "points", "dt_max", "dt_min"},
            convergence_rows(rows));
}

Json manifest(const Spec& spec, const std::string& shard, const Json& engines) {
  return {{"modalbench_version", build_info::kModalbenchVersion},
          {"git_commit", build_info::kGitCommit},
          {"compiler", build_info::kCompiler},
          {"build_type", build_info::kBuildType},
          {"cxx_flags", build_info::kCxxFlags},
          {"cpu", cpu_model()},
          {"date", utc_now("%Y-%m-%dT%H:%M:%SZ")},
          {"inputs", spec_json(spec)},
          {"shard", shard.empty() ? Json(nullptr) : Json(shard)},
          {"engines", engines}};
}

Json engine_list() {
  Json out = Json::array();
  for (const Engine* e : registered_engines()) {
    out.push_back({{"name", e->name}, {"description", e->description}});
  }
  return out;
}

// Checks the results folder before any job starts.
void check_results_folder(const fs::path& out, const Spec& spec, const std::string& shard,
                          bool resume) {
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (!fs::is_directory(out, ec)) {
    throw InputError(fmt::format("--out {}: is not a folder", out.string()));
  }
  const auto m = read_json((out / "manifest.json").string());
  if (!m) {
    if (fs::directory_iterator(out, ec) != fs::directory_iterator()) {
      throw InputError(fmt::format(
          "--out {}: holds files but no sweep's manifest.json: choose an empty or new folder",
          out.string()));
    }
    return;
  }
  const bool same = (*m)["inputs"] == spec_json(spec) &&
                    (*m)["shard"] == (shard.empty() ? Json(nullptr) : Json(shard));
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

Json rebuild_summary(const std::string& results_dir, const Json& manifest) {
  const std::vector<Job> jobs = job_matrix(spec_from_json(manifest.at("inputs")));
  return summary_rows(jobs, fs::path(results_dir));
}

}  // namespace modalbench::sweep
