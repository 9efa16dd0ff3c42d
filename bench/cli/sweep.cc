// modalbench sweep: the job matrix of a sweep file and the command line, run
// into a results folder (bench/sweep/ does the work).
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "bench/cli/commands.h"
#include "bench/common/folder_lock.h"
#include "bench/records/json.h"
#include "bench/stability/command.h"
#include "bench/sweep/engines.h"
#include "bench/sweep/jobs.h"
#include "bench/sweep/spec.h"
#include "bench/sweep/summary.h"
#include "core/error.h"
#include "core/input_file.h"
#include "core/parse.h"

namespace modalbench::cli {

namespace fs = std::filesystem;

namespace {

// The sweep's inputs: the file (or the built-in default sweep), then the
// command line's overrides.
sweep::Spec sweep_spec(const SweepOptions& o) {
  sweep::Spec spec;
  std::vector<std::string> engine_patterns;
  if (o.config.empty()) {
    sweep::read_sweep_file(sweep::default_sweep_toml(), "scenarios/default-sweep.toml (built in)",
                           spec, engine_patterns);
  } else {
    // Read as every input is (core/input_file.h): a folder, a FIFO or a
    // device is refused, never waited on.
    const std::string text =
        read_input_file(o.config, input_kinds::kSweep, "--config " + printable(o.config));
    sweep::read_sweep_file(text, o.config, spec, engine_patterns);
  }
  if (o.engines) engine_patterns = sweep::split_list(*o.engines, "--engines");
  if (o.scenarios) {
    spec.scenarios = sweep::split_list(*o.scenarios, "--scenarios");
    // The file's own time steps of the scenarios still in the sweep.
    std::erase_if(spec.scenario_dts, [&](const auto& own) {
      return std::find(spec.scenarios.begin(), spec.scenarios.end(), own.first) ==
             spec.scenarios.end();
    });
  }
  if (o.dts) {  // every scenario's
    spec.scenario_dts.clear();
    spec.dts.clear();
    for (const std::string& d : sweep::split_list(*o.dts, "--dt")) {
      spec.dts.push_back(sweep::positive_number(d, "--dt " + *o.dts + ": " + d));
    }
  }
  if (o.duration) spec.duration = sweep::positive_number(*o.duration, "--duration");
  if (o.output_every < 0) {
    throw InputError(fmt::format("--output-every {}: must be >= 1", o.output_every));
  }
  if (o.output_every > 0) spec.output_every = o.output_every;
  spec.engines = sweep::expand_engines(engine_patterns);
  for (const std::string& item : o.engine_options) {
    spec.engine_options.push_back(sweep::parse_engine_option(item));
  }
  sweep::check_engine_options(spec);  // before any job runs
  return spec;
}

}  // namespace

int run_sweep(const SweepOptions& o) {
  const sweep::Spec spec = sweep_spec(o);
  if (o.jobs < 0) throw InputError(fmt::format("--jobs {}: must be >= 1", o.jobs));
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t parallel = o.jobs > 0 ? static_cast<std::size_t>(o.jobs) : cores;

  if (o.out.empty()) throw InputError("--out '': give the results folder");
  if (o.stability) stability::check_sweep_stability(o.out, spec.scenarios, spec.duration);
  const std::string shard = o.shard.value_or("");
  std::vector<sweep::Job> jobs = sweep::job_matrix(spec);
  if (o.shard) jobs = sweep::shard_jobs(jobs, shard);
  const fs::path out(o.out);
  // One writer per results folder: a folder another sweep is writing is
  // refused at once, and one that cannot be this sweep's before anything is
  // made in it; then the lock is taken (the folder made if new) and only
  // then is the folder checked again and written, so that of two sweeps
  // started together into one new folder exactly one runs.
  refuse_if_locked(out);
  sweep::check_results_folder(out, spec, shard, o.resume);
  const FolderLock lock(out, o.resume ? "sweep --resume" : "sweep");
  sweep::check_results_folder(out, spec, shard, o.resume);
  const std::vector<VariantInfo> variants = sweep::variant_list(spec);
  write_json((out / "manifest.json").string(),
             to_json(sweep::manifest(spec, shard, sweep::engine_list(), variants)));

  // On --resume, every job whose folder does not hold a finished, whole
  // result runs again: never run, interrupted, damaged, or failed.
  std::vector<sweep::Job> pending;
  for (const sweep::Job& job : jobs) {
    std::string why;
    if (!o.resume || !sweep::job_done(out / job.folder, job, why)) {
      if (o.resume && why != "not run") {
        fmt::print(stderr, "sweep: {} runs again: {}\n", job.folder, why);
      }
      pending.push_back(job);
    }
  }
  fmt::print(stderr, "sweep: {} jobs ({} to run), {} at a time, into {}\n", jobs.size(),
             pending.size(), parallel, out.string());

  const sweep::RunOutcome outcome = sweep::run_jobs(pending, spec, out, parallel, o.verbose);
  sweep::write_summary(jobs, out, variants);
  if (outcome.interrupted != 0) {
    fmt::print(stderr, "sweep: interrupted; {} jobs unfinished, run again with --resume\n",
               outcome.unfinished);
    return 128 + outcome.interrupted;
  }
  fmt::print(stderr, "sweep: wrote {}/summary.csv, summary.json, convergence.csv, manifest.json\n",
             out.string());
  if (o.stability) {
    // Each scenario once, at its own dt (the search's start) and the
    // sweep's duration; a shard's is the same as any other's.
    std::vector<Scenario> scenarios;
    for (const std::string& name : spec.scenarios) {
      Scenario s = find_scenario(name, stability::sweep_duration(spec.duration));
      if (spec.duration) s.duration = *spec.duration;
      scenarios.push_back(std::move(s));
    }
    if (stability::sweep_stability(spec.engines, scenarios, out.string(), parallel) > 0) return 1;
  }
  return 0;
}

Command add_sweep_command(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* sweep = app.add_subcommand(
      "sweep", "Run the matrix of engine variants x scenarios x time steps, each job isolated");
  sweep
      ->add_option("--config", o->config,
                   "Sweep file (default: the built-in scenarios/default-sweep.toml)")
      ->type_name("FILE");
  sweep
      ->add_option("--engines", o->engines,
                   "engine:variant names or globs, comma-separated ('simbody:*,mujoco:rk4')")
      ->type_name("LIST");
  sweep->add_option("--scenarios", o->scenarios, "Scenario names or files, comma-separated")
      ->type_name("LIST");
  sweep
      ->add_option("--dt", o->dts,
                   "Time steps, comma-separated ('1e-3,1e-4'), for every scenario (in place of the "
                   "sweep file's dt and scenario_dt)")
      ->type_name("LIST");
  sweep->add_option("--duration", o->duration, "Simulated time of every job, s")
      ->type_name("SECONDS");
  sweep->add_option("--jobs", o->jobs, "Jobs at a time (default: the number of cores)")
      ->type_name("N");
  sweep->add_option("--out", o->out, "Results folder")->required()->type_name("DIR");
  sweep->add_flag("--resume", o->resume, "Run only the jobs the results folder does not hold yet");
  sweep->add_flag("--stability", o->stability,
                  "Also find every variant's stability boundary on every scenario, into "
                  "OUT/stability/");
  sweep->add_flag("--verbose", o->verbose,
                  "One line per job, also on a terminal (where the progress is one line)");
  sweep
      ->add_option("--shard", o->shard,
                   "Run the I-th of N deterministic parts of the matrix (I from 1)")
      ->type_name("I/N");
  sweep
      ->add_option("--output-every", o->output_every,
                   "Each trajectory.csv keeps every Nth step (default: about trajectory_rows rows)")
      ->type_name("N");
  sweep
      ->add_option("--engine-opt", o->engine_options,
                   "An engine setting for every variant of the sweep, or for one engine or "
                   "variant: iterations=100, ode:quickstep:iterations=100 (repeatable)")
      ->type_name("[ENGINE[:VARIANT]:]NAME=VALUE")
      ->take_all()
      ->allow_extra_args(false);
  return {sweep, [o] { return run_sweep(*o); }};
}

}  // namespace modalbench::cli
