#include "bench/run/run_files.h"

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <iterator>
#include <thread>

#include <fmt/format.h>

#include "bench/common/output_file.h"

namespace modalbench {

namespace {

void write_trajectory(const RunResult& r, const std::string& path, std::int64_t every, int digits) {
  OutputFile out(path);
  fmt::memory_buffer b;
  // t, then each value of the state, of the reference and of the linear
  // solution (t,theta,x,thetadot,xdot,theta_ref,... for the hinge).
  const std::vector<std::string> names = value_names(r.scenario.parameters);
  b.push_back('t');
  for (const char* suffix : {"", "_ref", "_lin"}) {
    for (const std::string& name : names)
      fmt::format_to(std::back_inserter(b), ",{}{}", name, suffix);
  }
  b.push_back('\n');
  const std::size_t n = r.trajectory.t.size();
  const auto stride = static_cast<std::size_t>(every);
  auto put = [&](double v, bool last) {
    // 0 digits: the shortest text that reads back as the same double.
    if (digits > 0) {
      fmt::format_to(std::back_inserter(b), "{:.{}g}", v, digits);
    } else {
      fmt::format_to(std::back_inserter(b), "{}", v);
    }
    b.push_back(last ? '\n' : ',');
  };
  for (std::size_t k = 0; k < n; ++k) {
    if (k % stride != 0 && k + 1 != n) continue;  // always keep the last step
    put(r.trajectory.t[k], false);
    const State* rows[] = {&r.trajectory.q[k], &r.reference().q[k], &r.linear().q[k]};
    for (std::size_t row = 0; row < 3; ++row) {
      const std::span<const double> values = rows[row]->values();
      for (std::size_t c = 0; c < values.size(); ++c) {
        put(values[c], row == 2 && c + 1 == values.size());
      }
    }
    if (b.size() > (1 << 16)) {
      out.write({b.data(), b.size()});
      b.clear();
    }
  }
  out.write({b.data(), b.size()});
  out.commit();
}

ModeValues mode_values(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

}  // namespace

JobMetrics job_metrics(const RunResult& r) {
  JobMetrics m;
  m.engine = r.engine;
  m.variant = r.variant;
  m.scenario = r.scenario.name;
  m.scenario_source = r.scenario.source;
  m.parameters = r.scenario.parameters;
  m.initial = r.scenario.initial;
  m.dt = r.dt;
  m.duration = r.scenario.duration;
  m.simulated_seconds = r.trajectory.t.back();
  m.steps = r.steps;
  m.planned_steps = r.planned_steps;
  m.wall_seconds = r.wall_seconds;
  m.ns_per_step = r.steps > 0 ? 1e9 * r.wall_seconds / static_cast<double>(r.steps) : 0.0;
  m.diverged = r.diverged;
  if (r.diverged) m.diverged_at = r.diverged_at;
  m.vs_nonlinear = r.vs_nonlinear;
  m.vs_linear = r.vs_linear;
  m.energy = r.energy;
  m.omega = mode_values(r.modes.omega);
  m.measured_omega = mode_values(r.measured.omega);
  m.reference_omega = mode_values(r.reference_fit.omega);
  m.measured_omega_relative_error =
      mode_values((r.measured.omega - r.reference_fit.omega).cwiseQuotient(r.reference_fit.omega));
  m.modal_damping = mode_values(r.measured.growth_rate);
  m.reference_modal_damping = mode_values(r.reference_fit.growth_rate);
  m.modal_amplitudes = mode_values(r.measured.amplitude);
  // An undamped system's exact damping ratios are 0.
  m.damping_ratio = r.references->linear.damped
                        ? mode_values(r.references->linear.damped->modes.damping_ratio)
                        : ModeValues(static_cast<std::size_t>(r.modes.omega.size()), 0.0);
  m.measured_damping_ratio = mode_values(damping_ratio(r.measured));
  m.reference_damping_ratio = mode_values(damping_ratio(r.reference_fit));
  m.reference_method =
      "Boost.Odeint Runge-Kutta-Fehlberg 7(8), tolerance 1e-13, septic Hermite dense output";
  m.reference_max_relative_energy_error = r.reference_energy_error;
  m.engine_info = r.engine_info;
  m.engine_options.assign(r.engine_options.begin(), r.engine_options.end());
  if (r.scenario.parameters.joint == Joint::kBall) {
    m.spin_max_abs = r.spin_max_abs;
    m.precession_rate = {r.precession_rate, r.reference_precession_rate};
  }
  if (r.constraint_drift) {
    m.constraint_drift = JobMetrics::Drift{r.constraint_drift->pivot, r.constraint_drift->rail};
  }
  m.engine_statistics = r.engine_statistics;
  // The machine-independent cost (docs/model.md, "Dynamics evaluations"),
  // where the adapter counts it.
  for (const auto& [name, value] : r.engine_statistics) {
    if (name != "dynamics_evaluations") continue;
    m.dynamics_evaluations = JobMetrics::Evaluations{
        value, r.steps > 0 ? std::optional(value / static_cast<double>(r.steps)) : std::nullopt,
        m.info("dynamics_evaluations")};
  }
  m.variant_info = r.variant_info;
  return m;
}

Json metrics_json(const RunResult& r) { return to_json(job_metrics(r)); }

std::string measurements_text(const RunResult& r) {
  const ErrorStats& n = r.vs_nonlinear;
  const ErrorStats& l = r.vs_linear;
  const bool ball = r.scenario.parameters.joint == Joint::kBall;
  const std::size_t x = coordinate_count(r.scenario.parameters) - 1;
  std::string text = fmt::format(
      "  theta error vs nonlinear reference: rms {:.3e} rad ({:.3e} of peak), max {:.3e} rad\n"
      "  theta error vs eigen-solution:      rms {:.3e} rad ({:.3e} of peak), max {:.3e} rad\n",
      n.rms[0], n.rms_normalized[0], n.max[0], l.rms[0], l.rms_normalized[0], l.max[0]);
  if (ball) {
    text += fmt::format(
        "  phi error vs nonlinear reference:   rms {:.3e} rad ({:.3e} of peak), max {:.3e} rad\n",
        n.rms[1], n.rms_normalized[1], n.max[1]);
  }
  text += fmt::format(
      "  x error vs nonlinear reference:     rms {:.3e} m ({:.3e} of peak), max {:.3e} m\n"
      "  energy drift: final {:.3e}, largest {:.3e} (relative)\n",
      n.rms[x], n.rms_normalized[x], n.max[x], r.energy.final_value, r.energy.max_abs);
  if (ball) {
    text += fmt::format("  spin about the rod: largest {:.3e} rad/s\n", r.spin_max_abs);
    text += fmt::format("  swing-plane precession: {:.6g} rad/s, reference {:.6g} rad/s\n",
                        r.precession_rate, r.reference_precession_rate);
  }
  if (r.constraint_drift) {
    text += fmt::format("  constraint drift: pivot {:.3e} m, rail {:.3e} m (largest)\n",
                        r.constraint_drift->pivot, r.constraint_drift->rail);
  }
  for (Eigen::Index i = 0; i < r.modes.omega.size(); ++i) {
    text += fmt::format(
        "  mode {}: omega measured {:.9g} rad/s, reference {:.9g}, eigen {:.9g}; "
        "growth rate {:.3e} 1/s\n",
        i + 1, r.measured.omega(i), r.reference_fit.omega(i), r.modes.omega(i),
        r.measured.growth_rate(i));
  }
  return text;
}

void write_run_files(const RunResult& r, const Json& metrics, const std::string& folder,
                     std::int64_t every, int digits) {
  write_trajectory(r, folder + "/trajectory.csv", every, digits);
  write_json(folder + "/metrics.json", metrics);  // last: its presence marks a complete result
}

void inject_test_fault(const EngineVariant& ev) {
  const char* fault = std::getenv("MODALBENCH_TEST_FAULT");
  if (fault == nullptr) return;
  const std::string text = fault;
  const auto eq = text.rfind('=');
  if (eq == std::string::npos || text.substr(0, eq) != ev.full_name()) return;
  const std::string kind = text.substr(eq + 1);
  if (kind == "abort") std::abort();
  if (kind == "segv") {
    // A crash ends the process by the signal, as it does for a user; a
    // sanitizer's own SIGSEGV handler would turn it into exit 1 instead.
    std::signal(SIGSEGV, SIG_DFL);
    std::raise(SIGSEGV);
  }
  if (kind == "hang") {
    for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
  }
}

}  // namespace modalbench
