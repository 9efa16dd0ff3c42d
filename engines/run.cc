#include "engines/run.h"

#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "core/reference.h"

namespace modalbench {

namespace {

bool divergent(const State& s) {
  return !(std::isfinite(s.theta) && std::isfinite(s.x) && std::isfinite(s.thetadot) &&
           std::isfinite(s.xdot)) ||
         std::abs(s.theta) > kDivergenceLimit || std::abs(s.x) > kDivergenceLimit;
}

Trajectory sample(const std::vector<double>& times, const auto& f) {
  Trajectory out;
  out.t = times;
  out.q.reserve(times.size());
  for (double t : times) out.q.push_back(f(t));
  return out;
}

}  // namespace

RunResult run(const EngineVariant& ev, const Scenario& scenario, const RunSettings& settings) {
  RunResult r;
  r.engine = std::string(ev.engine->name);
  r.variant = std::string(ev.variant->name);
  r.scenario = scenario;
  r.dt = settings.dt > 0.0 ? settings.dt : scenario.dt;
  r.planned_steps = scenario.steps(r.dt);
  if (r.planned_steps > kMaxSteps) {
    throw InputError(fmt::format(
        "scenario '{}': {} s at dt {} s is {} steps, more than the {} a run keeps in memory "
        "(the trajectory and both references at every step); use a larger dt or a shorter "
        "duration",
        scenario.name, scenario.duration, r.dt, r.planned_steps, kMaxSteps));
  }

  BuildResult built = ev.engine->build(scenario, *ev.variant, r.dt, settings.options);
  if (!built.simulation) {
    throw RefusedError(fmt::format("{} cannot run scenario '{}': {}", ev.full_name(), scenario.name,
                                   built.refusal));
  }
  r.engine_info = std::move(built.info);
  Simulation& sim = *built.simulation;

  const State s0 = scenario.initial_state();
  sim.set_state(s0);
  Trajectory& tr = r.trajectory;
  const auto capacity = static_cast<std::size_t>(r.planned_steps) + 1;
  tr.t.reserve(capacity);
  tr.q.reserve(capacity);
  tr.t.push_back(sim.time());
  tr.q.push_back(sim.state());

  // Constraint drift is read each step only from engines that have it.
  std::optional<ConstraintDrift> drift = sim.constraint_drift();
  auto track_drift = [&] {
    const ConstraintDrift d = *sim.constraint_drift();
    drift->pivot = std::max(drift->pivot, std::abs(d.pivot));
    drift->rail = std::max(drift->rail, std::abs(d.rail));
  };
  if (drift) *drift = {};

  const auto start = std::chrono::steady_clock::now();
  for (std::int64_t i = 0; i < r.planned_steps; ++i) {
    sim.step();
    const State s = sim.state();
    if (divergent(s)) {
      r.diverged = true;
      r.diverged_at = sim.time();
      break;
    }
    tr.t.push_back(sim.time());
    tr.q.push_back(s);
    if (drift) track_drift();
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.constraint_drift = drift;
  r.engine_statistics = sim.statistics();
  r.steps = static_cast<std::int64_t>(tr.t.size()) - 1 + (r.diverged ? 1 : 0);

  // The references at the engine's own step times (the engine's clock may
  // differ from i * dt by round-off; the reference covers it).
  const NonlinearReference reference(scenario.parameters, s0, std::max(tr.t.back(), r.dt));
  r.reference_energy_error = reference.max_relative_energy_error();
  const ModalResponse linear = linear_response(scenario.parameters, s0);
  r.modes = linear.modes;
  r.reference = sample(tr.t, [&](double t) { return reference.state(t); });
  r.linear = sample(tr.t, [&](double t) { return linear.state(t); });
  r.vs_nonlinear = trajectory_errors(tr, r.reference);
  r.vs_linear = trajectory_errors(tr, r.linear);
  r.energy = energy_drift(scenario.parameters, tr);
  r.measured = fit_modes(r.modes, tr);
  r.reference_fit = fit_modes(r.modes, r.reference);
  return r;
}

}  // namespace modalbench
