// modalbench workprecision: a sweep's errors joined with modalbench-bench's
// times per step, error against cost.
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench/cli/commands.h"
#include "bench/records/benchmark_results.h"
#include "bench/records/json.h"
#include "bench/records/summary.h"
#include "core/error.h"

namespace modalbench::cli {

namespace fs = std::filesystem;

int run_workprecision(const WorkPrecisionOptions& options) {
  const fs::path summary_path = fs::path(options.results) / "summary.json";
  if (!fs::is_directory(options.results)) {
    throw InputError(fmt::format("{}: no such results folder (write one with modalbench sweep)",
                                 options.results));
  }
  // Read and checked as every summary is (a damaged one is named with its
  // field), then joined as its rows' JSON.
  const Json summary = read_json_file(summary_path.string());
  summary_from_json(summary, summary_path.string());
  const BenchmarkResults bench = read_benchmark_results(options.bench);
  const WorkPrecision wp = work_precision(summary, bench);
  const std::vector<std::string> columns = {"engine",           "variant",
                                            "scenario",         "dt",
                                            "status",           "rms_theta_vs_nonlinear",
                                            "ns_per_step",      "cpu_seconds_per_simulated_second",
                                            "real_time_factor", "benchmark",
                                            "benchmark_error"};
  if (wp.rows.empty()) {
    throw InputError(
        fmt::format("{} and {}: no sweep job has a step/ benchmark at its variant, "
                    "scenario and dt",
                    summary_path.string(), options.bench));
  }
  write_csv(options.out, columns, wp.rows);
  fmt::print(stderr,
             "workprecision: wrote {} ({} jobs with a timing; {} of the sweep's jobs have no "
             "step/ benchmark at their scenario and dt)\n",
             options.out, wp.rows.size(), wp.unmatched);
  return 0;
}

Command add_workprecision_command(CLI::App& app) {
  auto o = std::make_shared<WorkPrecisionOptions>();
  CLI::App* workprecision = app.add_subcommand(
      "workprecision",
      "Join a sweep's errors with modalbench-bench's times per step: error against cost");
  workprecision->add_option("results", o->results, "A sweep's results folder")
      ->required()
      ->type_name("RESULTS_DIR");
  workprecision->add_option("--bench", o->bench, "modalbench-bench JSON output")
      ->required()
      ->type_name("BENCH.json");
  workprecision->add_option("--out", o->out, "CSV file to write")->required()->type_name("FILE");
  return {workprecision, [o] { return run_workprecision(*o); }};
}

}  // namespace modalbench::cli
