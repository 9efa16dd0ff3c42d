// Fixed-step integrators written directly on the 4-state system: the
// cross-check for engine adapters (docs/adding-an-engine.md: every first-order
// engine integrator here is one semi-implicit Euler step) and the cost floor of
// the problem.
#pragma once

#include "core/model.h"

namespace modalbench {

/// One semi-implicit (symplectic) Euler step: the velocities from the
/// accelerations at the start, then the positions from the new velocities.
inline State semi_implicit_euler_step(const Parameters& p, const State& s, double dt) {
  const Accelerations a = accelerations(p, s.theta, s.x);
  const double thetadot = s.thetadot + dt * a.theta;
  const double xdot = s.xdot + dt * a.x;
  return {s.theta + dt * thetadot, s.x + dt * xdot, thetadot, xdot};
}

/// One classical fourth-order Runge-Kutta step.
inline State rk4_step(const Parameters& p, const State& s, double dt) {
  auto add = [](const State& a, const State& b, double h) {
    return State{a.theta + h * b.theta, a.x + h * b.x, a.thetadot + h * b.thetadot,
                 a.xdot + h * b.xdot};
  };
  const State k1 = derivative(p, s);
  const State k2 = derivative(p, add(s, k1, 0.5 * dt));
  const State k3 = derivative(p, add(s, k2, 0.5 * dt));
  const State k4 = derivative(p, add(s, k3, dt));
  const double w = dt / 6.0;
  return {s.theta + w * (k1.theta + 2 * k2.theta + 2 * k3.theta + k4.theta),
          s.x + w * (k1.x + 2 * k2.x + 2 * k3.x + k4.x),
          s.thetadot + w * (k1.thetadot + 2 * k2.thetadot + 2 * k3.thetadot + k4.thetadot),
          s.xdot + w * (k1.xdot + 2 * k2.xdot + 2 * k3.xdot + k4.xdot)};
}

}  // namespace modalbench
