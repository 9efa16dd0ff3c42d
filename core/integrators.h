// Fixed-step integrators written directly on the 4-state system: the
// cross-check for engine adapters (docs/adding-an-engine.md: every first-order
// engine integrator here is one semi-implicit Euler step, velocities first
// with the damping explicit or implicit, or positions first) and the cost floor of the problem. `t`
// is the time at the step's start; it matters only to a forced system.
#pragma once

#include "core/model.h"

namespace modalbench {

/// One semi-implicit (symplectic) Euler step: the velocities from the
/// accelerations at the start (the damping of the starting velocities, the
/// forcing at t), then the positions from the new velocities.
inline PlanarState semi_implicit_euler_step(const Parameters& p, const PlanarState& s, double dt,
                                            double t = 0.0) {
  const Accelerations a = accelerations(p, s, t);
  const double thetadot = s.thetadot + dt * a.theta;
  const double xdot = s.xdot + dt * a.x;
  return {s.theta + dt * thetadot, s.x + dt * xdot, thetadot, xdot};
}

/// One positions-first semi-implicit (symplectic) Euler step, the adjoint
/// of semi_implicit_euler_step: the positions from the starting velocities,
/// x' = x + h v, then the velocities from the accelerations of the new
/// positions, v' = v + h a(x', v, t + h): the spring and gravity of x', the
/// damping of the starting velocities v (explicit, as the other schemes
/// here), the forcing at t + h, the time of the positions the kick sees
/// (time drifts with the positions). Engines that move the bodies before
/// solving their velocities (Chipmunk's cpSpaceStep) take this step.
inline PlanarState semi_implicit_euler_positions_first_step(const Parameters& p,
                                                            const PlanarState& s, double dt,
                                                            double t = 0.0) {
  const PlanarState moved{s.theta + dt * s.thetadot, s.x + dt * s.xdot, s.thetadot, s.xdot};
  const Accelerations a = accelerations(p, moved, t + dt);
  return {moved.theta, moved.x, s.thetadot + dt * a.theta, s.xdot + dt * a.x};
}

/// One semi-implicit Euler step with the damping implicit: the damping
/// force of the new velocities, v' = (M v + h f) / (M + h C), f the spring's,
/// gravity's and the forcing's generalised forces at the start (C and M are
/// diagonal); then the positions from v'. Without damping it takes
/// semi_implicit_euler_step itself, so that the two agree exactly there.
inline PlanarState semi_implicit_euler_implicit_damping_step(const Parameters& p,
                                                             const PlanarState& s, double dt,
                                                             double t = 0.0) {
  if (!is_damped(p)) return semi_implicit_euler_step(p, s, dt, t);
  const Accelerations a = accelerations(p, s.theta, s.x);
  const Accelerations f = forcing(p, t);
  const double inertia = pivot_inertia(p);
  const double thetadot =
      (inertia * s.thetadot + dt * (inertia * a.theta + f.theta)) / (inertia + dt * p.c_theta);
  const double xdot = (p.m2 * s.xdot + dt * (p.m2 * a.x + f.x)) / (p.m2 + dt * p.c_x);
  return {s.theta + dt * thetadot, s.x + dt * xdot, thetadot, xdot};
}

/// One forward (explicit) Euler step of the whole state: the positions from
/// the starting velocities, the velocities from the starting accelerations
/// (damping and forcing at t). Simbody's explicit-euler takes it; unstable
/// at every step when undamped (docs/model.md, section 9).
inline PlanarState explicit_euler_step(const Parameters& p, const PlanarState& s, double dt,
                                       double t = 0.0) {
  const PlanarState d = derivative(p, s, t);
  return {s.theta + dt * d.theta, s.x + dt * d.x, s.thetadot + dt * d.thetadot,
          s.xdot + dt * d.xdot};
}

/// One classical fourth-order Runge-Kutta step, each stage at its own time
/// (t, t + dt/2, t + dt/2, t + dt).
inline PlanarState rk4_step(const Parameters& p, const PlanarState& s, double dt, double t = 0.0) {
  auto add = [](const PlanarState& a, const PlanarState& b, double h) {
    return PlanarState{a.theta + h * b.theta, a.x + h * b.x, a.thetadot + h * b.thetadot,
                       a.xdot + h * b.xdot};
  };
  const double half = t + 0.5 * dt;
  const PlanarState k1 = derivative(p, s, t);
  const PlanarState k2 = derivative(p, add(s, k1, 0.5 * dt), half);
  const PlanarState k3 = derivative(p, add(s, k2, 0.5 * dt), half);
  const PlanarState k4 = derivative(p, add(s, k3, dt), t + dt);
  const double w = dt / 6.0;
  return {s.theta + w * (k1.theta + 2 * k2.theta + 2 * k3.theta + k4.theta),
          s.x + w * (k1.x + 2 * k2.x + 2 * k3.x + k4.x),
          s.thetadot + w * (k1.thetadot + 2 * k2.thetadot + 2 * k3.thetadot + k4.thetadot),
          s.xdot + w * (k1.xdot + 2 * k2.xdot + 2 * k3.xdot + k4.xdot)};
}

// The same schemes for any system (core/model.h's derivative, dispatched on
// the joint): the spherical system's cross-checks. On the planar system they
// take the same arithmetic as the planar steps above. A namespace of their
// own keeps the planar steps' names unambiguous where a step is passed by
// name.
namespace general {

/// One semi-implicit Euler step of any system: the rates from the
/// accelerations at the start (the damping of the starting rates, the
/// forcing at t), then the positions from the new rates.
inline State semi_implicit_euler_step(const Parameters& p, const State& s, double dt,
                                      double t = 0.0) {
  const State d = derivative(p, s, t);
  const std::size_t n = s.dof();
  State next(n);
  for (std::size_t i = 0; i < n; ++i) {
    next.qdot(i) = s.qdot(i) + dt * d.qdot(i);
    next.q(i) = s.q(i) + dt * next.qdot(i);
  }
  return next;
}

/// One classical fourth-order Runge-Kutta step of any system, each stage
/// at its own time.
inline State rk4_step(const Parameters& p, const State& s, double dt, double t = 0.0) {
  const auto add = [](const State& a, const State& b, double h) {
    State r = a;
    for (std::size_t i = 0; i < r.values().size(); ++i) r[i] += h * b[i];
    return r;
  };
  const double half = t + 0.5 * dt;
  const State k1 = derivative(p, s, t);
  const State k2 = derivative(p, add(s, k1, 0.5 * dt), half);
  const State k3 = derivative(p, add(s, k2, 0.5 * dt), half);
  const State k4 = derivative(p, add(s, k3, dt), t + dt);
  const double w = dt / 6.0;
  State next = s;
  for (std::size_t i = 0; i < next.values().size(); ++i) {
    next[i] += w * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  return next;
}

}  // namespace general

}  // namespace modalbench
