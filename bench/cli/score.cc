// modalbench score: a trajectory another tool wrote, measured like a run
// against the nonlinear reference and the eigen-solution at its own times
// (docs/results-format.md).
#include <fmt/format.h>

#include "bench/cli/commands.h"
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
  const ErrorStats& n = r.vs_nonlinear;
  fmt::print(
      "{}:{} (external, version {}) on '{}', dt {} s, {} rows every {} step(s), {} s "
      "simulated: {}\n",
      s.tool, s.variant, s.tool_version, r.scenario.name, r.dt, s.rows, s.sample_every,
      r.trajectory.t.back(), s.status_text);
  fmt::print(
      "  theta error vs nonlinear reference: rms {:.3e} rad ({:.3e} of peak), max {:.3e} rad\n",
      n.rms[0], n.rms_normalized[0], n.max[0]);
  fmt::print(
      "  theta error vs eigen-solution:      rms {:.3e} rad ({:.3e} of peak), max {:.3e} rad\n",
      r.vs_linear.rms[0], r.vs_linear.rms_normalized[0], r.vs_linear.max[0]);
  fmt::print("  x error vs nonlinear reference:     rms {:.3e} m ({:.3e} of peak), max {:.3e} m\n",
             n.rms[1], n.rms_normalized[1], n.max[1]);
  fmt::print("  energy drift: final {:.3e}, largest {:.3e} (relative)\n", r.energy.final_value,
             r.energy.max_abs);
  for (int i = 0; i < 2; ++i) {
    fmt::print(
        "  mode {}: omega measured {:.9g} rad/s, reference {:.9g}, eigen {:.9g}; "
        "growth rate {:.3e} 1/s\n",
        i + 1, r.measured.omega(i), r.reference_fit.omega(i), r.modes.omega(i),
        r.measured.growth_rate(i));
  }
  if (!written.empty()) fmt::print("  wrote {}\n", written);
  return 0;
}

}  // namespace modalbench::cli
