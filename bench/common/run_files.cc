#include "bench/common/run_files.h"

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <iterator>
#include <thread>

#include <fmt/format.h>

#include "bench/common/output_file.h"

namespace modalbench {

namespace {

Json errors_json(const ErrorStats& e) {
  return {{"rms", per_coordinate_json(e.rms)},
          {"max", per_coordinate_json(e.max)},
          {"rms_normalized", per_coordinate_json(e.rms_normalized)},
          {"max_normalized", per_coordinate_json(e.max_normalized)},
          {"reference_peak", per_coordinate_json(e.peak)}};
}

void write_trajectory(const RunResult& r, const std::string& path, std::int64_t every, int digits) {
  OutputFile out(path);
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b),
                 "t,theta,x,thetadot,xdot,theta_ref,x_ref,thetadot_ref,xdot_ref,theta_lin,x_lin,"
                 "thetadot_lin,xdot_lin\n");
  const std::size_t n = r.trajectory.t.size();
  const auto stride = static_cast<std::size_t>(every);
  for (std::size_t k = 0; k < n; ++k) {
    if (k % stride != 0 && k + 1 != n) continue;  // always keep the last step
    const State& q = r.trajectory.q[k];
    const State& e = r.reference().q[k];
    const State& l = r.linear().q[k];
    const double row[13] = {
        r.trajectory.t[k], q.theta, q.x,     q.thetadot, q.xdot,     e.theta, e.x,
        e.thetadot,        e.xdot,  l.theta, l.x,        l.thetadot, l.xdot};
    for (std::size_t c = 0; c < 13; ++c) {
      // 0 digits: the shortest text that reads back as the same double.
      if (digits > 0) {
        fmt::format_to(std::back_inserter(b), "{:.{}g}", row[c], digits);
      } else {
        fmt::format_to(std::back_inserter(b), "{}", row[c]);
      }
      b.push_back(c + 1 < 13 ? ',' : '\n');
    }
    if (b.size() > (1 << 16)) {
      out.write({b.data(), b.size()});
      b.clear();
    }
  }
  out.write({b.data(), b.size()});
  out.commit();
}

}  // namespace

Json metrics_json(const RunResult& r) {
  Json info = Json::object();
  for (const auto& [name, value] : r.engine_info) info[name] = value;
  Json options = Json::object();  // as given; engine_info has what the engine uses
  for (const auto& [name, value] : r.engine_options) options[name] = value;
  Json statistics = Json::object();
  for (const auto& [name, value] : r.engine_statistics) statistics[name] = value;
  const double simulated = r.trajectory.t.back();
  // The machine-independent cost (docs/model.md, "Dynamics evaluations"):
  // the adapter's count of the engine's dynamics evaluations, and what it
  // counts; null where the engine reports none.
  Json evaluations = nullptr;
  for (const auto& [name, value] : r.engine_statistics) {
    if (name != "dynamics_evaluations") continue;
    std::string counted;
    for (const auto& [key, text] : r.engine_info) {
      if (key == "dynamics_evaluations") counted = text;
    }
    evaluations = {
        {"total", value},
        {"per_step", r.steps > 0 ? Json(value / static_cast<double>(r.steps)) : Json(nullptr)},
        {"counted", counted}};
  }
  return {
      {"format_version", kResultsFormatVersion},
      {"engine", r.engine},
      {"variant", r.variant},
      {"scenario", r.scenario.name},
      {"scenario_source", r.scenario.source},
      {"parameters", parameters_json(r.scenario)},
      {"dt", r.dt},
      {"duration", r.scenario.duration},
      {"simulated_seconds", simulated},
      {"steps", r.steps},
      {"planned_steps", r.planned_steps},
      {"wall_seconds", r.wall_seconds},
      {"ns_per_step", r.steps > 0 ? 1e9 * r.wall_seconds / static_cast<double>(r.steps) : 0.0},
      {"diverged", r.diverged},
      {"diverged_at", r.diverged ? Json(r.diverged_at) : Json(nullptr)},
      {"errors",
       {{"vs_nonlinear", errors_json(r.vs_nonlinear)}, {"vs_linear", errors_json(r.vs_linear)}}},
      {"energy_drift", {{"final", r.energy.final_value}, {"max_abs", r.energy.max_abs}}},
      {"omega_rad_s", pair_json(r.modes.omega)},
      {"measured_omega_rad_s", pair_json(r.measured.omega)},
      {"reference_omega_rad_s", pair_json(r.reference_fit.omega)},
      {"measured_omega_relative_error",
       pair_json((r.measured.omega - r.reference_fit.omega).cwiseQuotient(r.reference_fit.omega))},
      {"modal_damping", pair_json(r.measured.growth_rate)},
      {"reference_modal_damping", pair_json(r.reference_fit.growth_rate)},
      {"modal_amplitudes", pair_json(r.measured.amplitude)},
      // The exact damping ratios: the damped linear response's, built with the
      // references; an undamped system's are 0.
      {"damping_ratio",
       pair_json(r.references->linear.damped ? r.references->linear.damped->modes.damping_ratio
                                             : Eigen::Vector2d::Zero().eval())},
      {"measured_damping_ratio", pair_json(damping_ratio(r.measured))},
      {"reference_damping_ratio", pair_json(damping_ratio(r.reference_fit))},
      {"reference",
       {{"method",
         "Boost.Odeint Runge-Kutta-Fehlberg 7(8), tolerance 1e-13, septic Hermite "
         "dense output"},
        {"max_relative_energy_error", r.reference_energy_error}}},
      {"engine_info", info},
      {"engine_options", options},
      {"constraint_drift", r.constraint_drift ? Json{{"pivot_max_abs", r.constraint_drift->pivot},
                                                     {"rail_max_abs", r.constraint_drift->rail}}
                                              : Json(nullptr)},
      {"engine_statistics", statistics},
      {"dynamics_evaluations", evaluations},
  };
}

std::string measurements_text(const RunResult& r) {
  const ErrorStats& n = r.vs_nonlinear;
  const ErrorStats& l = r.vs_linear;
  std::string text = fmt::format(
      "  theta error vs nonlinear reference: rms {:.3e} rad ({:.3e} of peak), max {:.3e} rad\n"
      "  theta error vs eigen-solution:      rms {:.3e} rad ({:.3e} of peak), max {:.3e} rad\n"
      "  x error vs nonlinear reference:     rms {:.3e} m ({:.3e} of peak), max {:.3e} m\n"
      "  energy drift: final {:.3e}, largest {:.3e} (relative)\n",
      n.rms[0], n.rms_normalized[0], n.max[0], l.rms[0], l.rms_normalized[0], l.max[0], n.rms[1],
      n.rms_normalized[1], n.max[1], r.energy.final_value, r.energy.max_abs);
  if (r.constraint_drift) {
    text += fmt::format("  constraint drift: pivot {:.3e} m, rail {:.3e} m (largest)\n",
                        r.constraint_drift->pivot, r.constraint_drift->rail);
  }
  for (int i = 0; i < 2; ++i) {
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
