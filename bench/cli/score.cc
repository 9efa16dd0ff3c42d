// modalbench score: a trajectory another tool wrote, measured like a run
// against the nonlinear reference and the eigen-solution at its own times
// (docs/results-format.md).
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/cli/commands.h"
#include "bench/run/run_files.h"
#include "bench/score/score.h"
#include "core/error.h"

namespace modalbench::cli {

int run_score(const ScoreOptions& options) {
  score::ScoreSettings settings;
  settings.scenario = options.scenario;
  for (const std::string& s : options.sets) settings.overrides.push_back(parse_override(s));
  settings.dt = options.dt;
  settings.name = options.name;
  const score::Scored s = score::score_file(options.trajectory, settings);
  const Json metrics = score::scored_metrics_json(s);
  std::string written;
  if (!options.out.empty()) written = score::write_scored(s, metrics, options.out);
  if (options.json) {
    fmt::print("{}\n", metrics.dump(2));
    return 0;
  }
  const RunResult& r = s.result;
  fmt::print(
      "{}:{} (external, version {}) on '{}', dt {} s, {} rows every {} step(s), {} s "
      "simulated: {}\n",
      s.tool, s.variant, s.tool_version, r.scenario.name, r.dt, s.rows, s.sample_every,
      r.trajectory.t.back(), s.status_text);
  // What the file declares of the tool's scheme, where it does.
  std::vector<std::string> declared;
  if (!s.precision.empty()) declared.push_back("precision " + s.precision);
  if (!s.scheme.empty()) declared.push_back("scheme " + s.scheme);
  if (s.nominal_order) declared.push_back(fmt::format("nominal order {}", *s.nominal_order));
  if (!declared.empty()) fmt::print("  declares {}\n", fmt::join(declared, ", "));
  fmt::print("{}", measurements_text(r));
  if (!written.empty()) fmt::print("  wrote {}\n", written);
  return 0;
}

Command add_score_command(CLI::App& app) {
  auto o = std::make_shared<ScoreOptions>();
  CLI::App* score = app.add_subcommand(
      "score", "Measure a trajectory another tool wrote like a run (docs/results-format.md)");
  score
      ->add_option("--scenario", o->scenario,
                   "Built-in scenario name or .toml file (default: the file's '# scenario:')")
      ->type_name("SCENARIO");
  score->add_option("--set", o->sets, "Override one field, e.g. --set k=200 (repeatable)")
      ->type_name("NAME=VALUE")
      ->take_all()
      ->allow_extra_args(false);
  score->add_option("--trajectory", o->trajectory, "The trajectory file (CSV)")
      ->required()
      ->type_name("FILE");
  score
      ->add_option("--dt", o->dt,
                   "The tool's time step (default: the file's '# dt:', else its rows' interval)")
      ->type_name("SECONDS");
  score
      ->add_option("--name", o->name,
                   "The tool and variant (default: the file's '# tool:' and '# variant:')")
      ->type_name("TOOL:VARIANT");
  score
      ->add_option("--out", o->out,
                   "Folder for metrics.json and trajectory.csv; a sweep's results folder takes "
                   "an external job")
      ->type_name("DIR");
  score->add_flag("--json", o->json, "Print metrics.json instead of a summary");
  return {score, [o] { return run_score(*o); }};
}

}  // namespace modalbench::cli
