// modalbench: the command-line tool. Parses the command line and dispatches
// to the subcommands of commands.h; maps errors to exit codes (0 success,
// 2 bad input or usage, 1 any other failure) with a one-line message.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "bench/cli/commands.h"
#include "core/error.h"
#include "core/parse.h"
#include "scenarios/scenario.h"

namespace {

using modalbench::cli::ScenarioOptions;

// An error message as the one line the README promises: a line break or
// other control character in it (from a value, a path, an engine's own
// message) is spelled out rather than printed.
std::string one_line(const char* message) {
  return modalbench::printable(message, std::string::npos);
}

void add_scenario_options(CLI::App* cmd, ScenarioOptions& options) {
  cmd->add_option("--scenario", options.scenario,
                  "Built-in scenario name or path to a scenario .toml file")
      ->capture_default_str();
  cmd->add_option("--set", options.sets,
                  "Override one field, e.g. --set k=200 --set theta0_deg=10 (repeatable)")
      ->type_name("NAME=VALUE")
      ->take_all()
      ->allow_extra_args(false);
}

// A flag that is a named --set override (--dt 1e-4 means --set dt=1e-4, with
// the same validation), kept apart so that errors name the flag.
void add_override_flag(CLI::App* cmd, ScenarioOptions& options, const std::string& field,
                       const std::string& help) {
  cmd->add_option_function<std::string>(
         "--" + field,
         [&options, field](const std::string& value) {
           options.extra.push_back({field, value, "--" + field});
         },
         help)
      ->type_name("SECONDS");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "modalbench: physics engines benchmarked on a 2-DOF pendulum-spring-cart with a known "
      "answer (docs/model.md).",
      "modalbench"};
  app.require_subcommand(1, 1);
  app.set_help_all_flag("--help-all", "Show the help of every subcommand");

  CLI::App* list = app.add_subcommand(
      "list", "List the engines with their variants, and the built-in scenarios");

  modalbench::cli::RunOptions run_options;
  CLI::App* run = app.add_subcommand(
      "run", "Run one engine variant on one scenario and measure it against both references");
  run->add_option("--engine", run_options.engine, "Engine variant, engine:variant (see 'list')")
      ->required()
      ->type_name("ENGINE:VARIANT");
  add_scenario_options(run, run_options.scenario);
  add_override_flag(run, run_options.scenario, "dt", "Time step (default: the scenario's dt)");
  add_override_flag(run, run_options.scenario, "duration",
                    "Simulated time (default: the scenario's duration)");
  run->add_option("--engine-opt", run_options.engine_options,
                  "An engine setting, e.g. --engine-opt erp=0.2 (repeatable)")
      ->type_name("NAME=VALUE")
      ->take_all()
      ->allow_extra_args(false);
  run->add_option("--out", run_options.out,
                  "Folder to write metrics.json and trajectory.csv into (made if missing)")
      ->type_name("DIR");
  run->add_flag("--json", run_options.json, "Print metrics.json instead of a summary");
  run->add_option("--output-every", run_options.output_every,
                  "trajectory.csv keeps every Nth step (default: at most ~10000 rows)")
      ->type_name("N");
  run->add_option("--trajectory-digits", run_options.trajectory_digits,
                  "Significant digits in trajectory.csv (default 0: every digit, exact)")
      ->type_name("N");

  modalbench::cli::SweepOptions sweep_options;
  CLI::App* sweep = app.add_subcommand(
      "sweep", "Run the matrix of engine variants x scenarios x time steps, each job isolated");
  sweep
      ->add_option("--config", sweep_options.config,
                   "Sweep file (default: the built-in scenarios/default-sweep.toml)")
      ->type_name("FILE");
  sweep
      ->add_option("--engines", sweep_options.engines,
                   "engine:variant names or globs, comma-separated ('simbody:*,mujoco:rk4')")
      ->type_name("LIST");
  sweep
      ->add_option("--scenarios", sweep_options.scenarios,
                   "Scenario names or files, comma-separated")
      ->type_name("LIST");
  sweep
      ->add_option("--dt", sweep_options.dts,
                   "Time steps, comma-separated ('1e-3,1e-4'), for every scenario (in place of the "
                   "sweep file's dt and scenario_dt)")
      ->type_name("LIST");
  sweep->add_option("--duration", sweep_options.duration, "Simulated time of every job, s")
      ->type_name("SECONDS");
  sweep->add_option("--jobs", sweep_options.jobs, "Jobs at a time (default: the number of cores)")
      ->type_name("N");
  sweep->add_option("--out", sweep_options.out, "Results folder")->required()->type_name("DIR");
  sweep->add_flag("--resume", sweep_options.resume,
                  "Run only the jobs the results folder does not hold yet");
  sweep->add_flag("--stability", sweep_options.stability,
                  "Also find every variant's stability boundary on every scenario, into "
                  "OUT/stability/");
  sweep->add_flag("--verbose", sweep_options.verbose,
                  "One line per job, also on a terminal (where the progress is one line)");
  sweep
      ->add_option("--shard", sweep_options.shard,
                   "Run the I-th of N deterministic parts of the matrix (I from 1)")
      ->type_name("I/N");
  sweep
      ->add_option("--output-every", sweep_options.output_every,
                   "Each trajectory.csv keeps every Nth step (default: about trajectory_rows rows)")
      ->type_name("N");
  sweep
      ->add_option("--engine-opt", sweep_options.engine_options,
                   "An engine setting for every variant of the sweep, or for one engine or "
                   "variant: iterations=100, ode:quickstep:iterations=100 (repeatable)")
      ->type_name("[ENGINE[:VARIANT]:]NAME=VALUE")
      ->take_all()
      ->allow_extra_args(false);

  modalbench::cli::MergeOptions merge_options;
  CLI::App* merge =
      app.add_subcommand("merge", "Merge the results folders of a sweep's shards into one");
  merge->add_option("dirs", merge_options.inputs, "The shards' results folders")
      ->required()
      ->type_name("DIR...");
  merge->add_option("--out", merge_options.out, "Merged results folder")
      ->required()
      ->type_name("DIR");

  modalbench::cli::AnalyzeOptions analyze_options;
  CLI::App* analyze =
      app.add_subcommand("analyze", "The eigen-solution of a scenario, like the paper's section 4");
  add_scenario_options(analyze, analyze_options.scenario);
  analyze->add_flag("--json", analyze_options.json, "Print one JSON object instead of text");

  modalbench::cli::ReferenceOptions reference_options;
  CLI::App* reference = app.add_subcommand(
      "reference", "Write the nonlinear reference and the eigen-solution sampled every dt as CSV");
  add_scenario_options(reference, reference_options.scenario);
  add_override_flag(reference, reference_options.scenario, "dt",
                    "Sampling interval (default: the scenario's dt)");
  add_override_flag(reference, reference_options.scenario, "duration",
                    "Time span (default: the scenario's duration)");
  reference->add_option("--out", reference_options.out, "CSV file to write")
      ->required()
      ->type_name("FILE");

  modalbench::cli::TimingOptions timing_options;
  CLI::App* timing = app.add_subcommand(
      "timing",
      "Tabulate a modalbench-bench JSON: time per step, the harness's overhead, the floor");
  timing
      ->add_option("bench", timing_options.bench, "modalbench-bench --benchmark_format=json output")
      ->required()
      ->type_name("BENCH.json");
  timing->add_option("--csv", timing_options.csv, "Also write the table as CSV")->type_name("FILE");

  modalbench::cli::WorkPrecisionOptions wp_options;
  CLI::App* workprecision = app.add_subcommand(
      "workprecision",
      "Join a sweep's errors with modalbench-bench's times per step: error against cost");
  workprecision->add_option("results", wp_options.results, "A sweep's results folder")
      ->required()
      ->type_name("RESULTS_DIR");
  workprecision->add_option("--bench", wp_options.bench, "modalbench-bench JSON output")
      ->required()
      ->type_name("BENCH.json");
  workprecision->add_option("--out", wp_options.out, "CSV file to write")
      ->required()
      ->type_name("FILE");

  modalbench::cli::CostOptions cost_options;
  CLI::App* cost = app.add_subcommand(
      "cost",
      "The CPU time per simulated second each variant needs to reach RMS theta errors of 1e-3, "
      "1e-6 and 1e-9 rad, and its efficiency");
  cost->add_option("results", cost_options.results, "A sweep's results folder")
      ->required()
      ->type_name("RESULTS_DIR");
  cost->add_option("--bench", cost_options.bench, "modalbench-bench JSON output")
      ->required()
      ->type_name("BENCH.json");
  cost->add_option("--scenario", cost_options.scenarios,
                   "Only this scenario of the sweep (repeatable; default: every one)")
      ->type_name("NAME");
  cost->add_option("--out", cost_options.out, "Also write the table as CSV to this file")
      ->type_name("FILE");
  cost->add_flag("--json", cost_options.json, "Print the table as JSON");

  modalbench::cli::FrfOptions frf_options;
  frf_options.scenario.scenario = "forced";
  CLI::App* frf = app.add_subcommand(
      "frf", "The frequency response of an engine variant beside the receptance and the reference");
  frf->add_option("--engine", frf_options.engine, "Engine variant, engine:variant (see 'list')")
      ->required()
      ->type_name("ENGINE:VARIANT");
  add_scenario_options(frf, frf_options.scenario);
  add_override_flag(frf, frf_options.scenario, "dt", "Time step (default: the scenario's dt)");
  frf->add_option("--omega", frf_options.omega,
                  "Forcing frequencies, rad/s, comma-separated (default: around both modes)")
      ->type_name("LIST");
  frf->add_option("--jobs", frf_options.jobs, "Points at a time (default: the number of cores)")
      ->type_name("N");
  frf->add_option("--out", frf_options.out, "Results folder, new or empty")
      ->required()
      ->type_name("DIR");

  modalbench::cli::ScoreOptions score_options;
  CLI::App* score = app.add_subcommand(
      "score", "Measure a trajectory another tool wrote like a run (docs/results-format.md)");
  score
      ->add_option("--scenario", score_options.scenario,
                   "Built-in scenario name or .toml file (default: the file's '# scenario:')")
      ->type_name("SCENARIO");
  score
      ->add_option("--set", score_options.sets, "Override one field, e.g. --set k=200 (repeatable)")
      ->type_name("NAME=VALUE")
      ->take_all()
      ->allow_extra_args(false);
  score->add_option("--trajectory", score_options.trajectory, "The trajectory file (CSV)")
      ->required()
      ->type_name("FILE");
  score
      ->add_option("--dt", score_options.dt,
                   "The tool's time step (default: the file's '# dt:', else its rows' interval)")
      ->type_name("SECONDS");
  score
      ->add_option("--name", score_options.name,
                   "The tool and variant (default: the file's '# tool:' and '# variant:')")
      ->type_name("TOOL:VARIANT");
  score
      ->add_option("--out", score_options.out,
                   "Folder for metrics.json and trajectory.csv; a sweep's results folder takes "
                   "an external job")
      ->type_name("DIR");
  score->add_flag("--json", score_options.json, "Print metrics.json instead of a summary");
  modalbench::cli::StabilityOptions stability_options;
  CLI::App* stability = app.add_subcommand(
      "stability", "The largest stable time step of engine variants on a scenario, beside theory");
  stability
      ->add_option("--engine", stability_options.engines,
                   "Engine variants, engine:variant or a glob ('*:*'); repeatable")
      ->required()
      ->type_name("ENGINE:VARIANT");
  add_scenario_options(stability, stability_options.scenario);
  stability
      ->add_option("--engine-opt", stability_options.engine_options,
                   "Engine option name=value, for every variant (repeatable)")
      ->type_name("NAME=VALUE");
  stability
      ->add_option("--jobs", stability_options.jobs,
                   "Variants at a time (default: the number of cores)")
      ->type_name("N");
  stability->add_option("--out", stability_options.out, "Results folder, new or empty")
      ->type_name("DIR");
  stability->add_flag("--json", stability_options.json, "Print the results as JSON");

  modalbench::cli::ReportOptions report_options;
  CLI::App* report = app.add_subcommand(
      "report",
      "Write a sweep's comparison report: index.html and README.md with figures and tables");
  report->add_option("results", report_options.results, "The sweep's results folder")
      ->required()
      ->type_name("RESULTS_DIR");
  report
      ->add_option("--bench", report_options.bench,
                   "modalbench-bench's JSON (--benchmark_out), for the cost figures and ranking")
      ->type_name("BENCH.json");
  report->add_option("--out", report_options.out, "Report folder (replaced whole if it is one)")
      ->required()
      ->type_name("REPORT_DIR");
  report->add_option("--gnuplot", report_options.gnuplot, "gnuplot to draw the figures with")
      ->type_name("PATH");
  report
      ->add_option("--frf", report_options.frf,
                   "modalbench frf results folders, for the Bode plots and resonance peaks")
      ->type_name("DIR...");
  report
      ->add_option("--baseline", report_options.baseline,
                   "An earlier run's results folder: adds \"What changed\" against it")
      ->type_name("OLD_DIR");
  report
      ->add_option("--baseline-bench", report_options.baseline_bench,
                   "The earlier run's modalbench-bench JSON, for the time per step (with --bench)")
      ->type_name("BENCH.json");

  modalbench::cli::CompareOptions compare_options;
  CLI::App* compare = app.add_subcommand(
      "compare",
      "Compare two sweeps' results: every accuracy metric, status and time per step; exit 1 "
      "when one got worse");
  compare->add_option("before", compare_options.before, "The earlier run's results folder")
      ->required()
      ->type_name("BEFORE_DIR");
  compare->add_option("after", compare_options.after, "The later run's results folder")
      ->required()
      ->type_name("AFTER_DIR");
  compare
      ->add_option("--bench-before", compare_options.bench_before,
                   "modalbench-bench's JSON of the earlier run, for the time per step")
      ->type_name("B.json");
  compare
      ->add_option("--bench-after", compare_options.bench_after,
                   "modalbench-bench's JSON of the later run")
      ->type_name("A.json");
  compare
      ->add_option("--tolerance", compare_options.tolerance,
                   "Relative change beyond which a metric is worse (default 1e-6)")
      ->type_name("REL");
  compare
      ->add_option("--out", compare_options.out,
                   "Folder to write compare.md and compare.json into (new, empty, or an earlier "
                   "comparison's)")
      ->type_name("DIR");
  compare
      ->add_option("--limit", compare_options.limit,
                   "Rows of each table on stdout (default 40; 0: all)")
      ->type_name("N");

  // An option given an empty value ('--out ""', '--engine ""') is an error,
  // never a default or a no-op: every option and argument that takes a value.
  for (CLI::App* sub : app.get_subcommands({})) {
    for (CLI::Option* opt : sub->get_options()) {
      if (opt->get_type_size() == 0) continue;  // a flag
      opt->check(CLI::Validator(
          [what = opt->get_type_name()](const std::string& value) {
            if (!value.empty()) return std::string();
            return fmt::format("'' is empty; give {}", what == "TEXT" ? "a value" : what);
          },
          "", "non-empty"));
    }
  }

  // An unknown first word is a mistyped command: say so, with the nearest
  // one, rather than CLI11's "a subcommand is required".
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      const std::string near = modalbench::closest_match(argv[1], names);
      std::string all;
      for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
      std::fprintf(
          stderr, "modalbench: unknown command '%s'%s (commands: %s)\n", one_line(argv[1]).c_str(),
          near.empty() ? "" : fmt::format("; did you mean '{}'?", near).c_str(), all.c_str());
      return 2;
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::fprintf(stderr, "modalbench: %s (see 'modalbench --help')\n", one_line(e.what()).c_str());
    return 2;
  }

  try {
    if (*list) return modalbench::cli::run_list();
    if (*run) return modalbench::cli::run_run(run_options);
    if (*sweep) return modalbench::cli::run_sweep(sweep_options);
    if (*merge) return modalbench::cli::run_merge(merge_options);
    if (*analyze) return modalbench::cli::run_analyze(analyze_options);
    if (*reference) return modalbench::cli::run_reference(reference_options);
    if (*timing) return modalbench::cli::run_timing(timing_options);
    if (*workprecision) return modalbench::cli::run_workprecision(wp_options);
    if (*cost) return modalbench::cli::run_cost(cost_options);
    if (*frf) return modalbench::cli::run_frf(frf_options);
    if (*score) return modalbench::cli::run_score(score_options);
    if (*stability) return modalbench::cli::run_stability(stability_options);
    if (*report) return modalbench::cli::run_report(report_options);
    if (*compare) return modalbench::cli::run_compare(compare_options);
    return 2;  // unreachable: require_subcommand(1, 1)
  } catch (const modalbench::InputError& e) {
    std::fprintf(stderr, "modalbench: %s\n", one_line(e.what()).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "modalbench: error: %s\n", one_line(e.what()).c_str());
    return 1;
  }
}
