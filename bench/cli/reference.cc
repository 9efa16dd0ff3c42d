// modalbench reference: the nonlinear reference and the eigen-solution
// sampled every dt, as CSV: at most limits::kMaxSteps + 1 rows, the
// scenario loader's limit.
#include <algorithm>
#include <cstdint>
#include <iterator>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench/cli/commands.h"
#include "bench/common/output_file.h"
#include "core/error.h"
#include "core/metrics.h"
#include "core/modal.h"
#include "core/parse.h"
#include "core/reference.h"

namespace modalbench::cli {

int run_reference(const ReferenceOptions& options) {
  if (options.out.empty()) {
    throw InputError("--out '': empty; give the CSV file to write, e.g. --out reference.csv");
  }
  // Only a regular file (or none yet) is replaced: renaming the CSV onto a
  // device, a FIFO or a folder would replace that instead.
  if (const std::string kind = non_regular_file_kind(options.out); !kind.empty()) {
    throw InputError(fmt::format("--out {}: is {}, not a file to write the CSV to",
                                 printable(options.out), kind));
  }
  const Scenario s = options.scenario.resolve();
  // The loader keeps the scenario's step count within limits::kMaxSteps;
  // a sample per step and one at 0.
  const std::int64_t samples = s.steps(s.dt);
  if (samples < 1 || samples > limits::kMaxSteps) {
    throw InputError(fmt::format("--dt {}: {} s / {} s gives {} samples, outside 2 to {}", s.dt,
                                 s.duration, s.dt, samples, limits::kMaxSteps + 1));
  }
  OutputFile out(options.out);  // checks the destination before the work

  // The last sample may pass the duration by round-off: cover it.
  const double t_end = std::max(s.duration, static_cast<double>(samples) * s.dt);
  const State s0 = s.initial_state();
  const NonlinearReference reference(s.parameters, s0, t_end);
  const ModalResponse linear = linear_response(s.parameters, s0);

  fmt::memory_buffer buffer;
  buffer.reserve(1 << 16);
  auto flush = [&] {
    out.write({buffer.data(), buffer.size()});
    buffer.clear();
  };
  // The system's values, then the linear response's (_lin), then the energy:
  // t,theta,x,thetadot,xdot,theta_lin,... for the planar system,
  // t,theta,phi,x,thetadot,phidot,xdot,theta_lin,... for the spherical one.
  const std::vector<std::string> names = value_names(s.parameters);
  fmt::format_to(std::back_inserter(buffer), "t");
  for (const std::string& name : names) fmt::format_to(std::back_inserter(buffer), ",{}", name);
  for (const std::string& name : names) fmt::format_to(std::back_inserter(buffer), ",{}_lin", name);
  fmt::format_to(std::back_inserter(buffer), ",energy\n");
  for (std::int64_t i = 0; i <= samples; ++i) {
    // t from the index, not accumulated: no drift over a long run.
    const double t = static_cast<double>(i) * s.dt;
    const State q = reference.state(t);
    const State l = linear.state(t);
    // {} prints the shortest representation that reads back to the same double.
    fmt::format_to(std::back_inserter(buffer), "{}", t);
    for (double v : q.values()) fmt::format_to(std::back_inserter(buffer), ",{}", v);
    for (double v : l.values()) fmt::format_to(std::back_inserter(buffer), ",{}", v);
    fmt::format_to(std::back_inserter(buffer), ",{}\n", energy(s.parameters, q));
    if (buffer.size() > (1 << 16)) flush();
  }
  flush();
  out.commit();
  fmt::print(stderr,
             "modalbench: wrote {} ({} samples, dt {} s, 0 to {} s); reference: {} steps, "
             "max relative energy error {:.3g}\n",
             out.path(), samples + 1, s.dt, static_cast<double>(samples) * s.dt, reference.steps(),
             reference.max_relative_energy_error());
  return 0;
}

Command add_reference_command(CLI::App& app) {
  auto o = std::make_shared<ReferenceOptions>();
  CLI::App* reference = app.add_subcommand(
      "reference", "Write the nonlinear reference and the eigen-solution sampled every dt as CSV");
  add_scenario_options(reference, o->scenario);
  add_override_flag(reference, o->scenario, "dt", "Sampling interval (default: the scenario's dt)");
  add_override_flag(reference, o->scenario, "duration",
                    "Time span (default: the scenario's duration)");
  reference->add_option("--out", o->out, "CSV file to write")->required()->type_name("FILE");
  return {reference, [o] { return run_reference(*o); }};
}

}  // namespace modalbench::cli
