// What the adapters of engines in maximal coordinates (ODE, Box2D, Chipmunk)
// share: the pendulum's generalised coordinates read back from its bodies.
#pragma once

#include <cmath>
#include <numbers>

#include "core/model.h"

namespace modalbench {

/// Sets state.theta and state.thetadot from the bob's centre (x, z) relative
/// to the pivot, z up, and its velocity (vx, vz). Trap (hinge angle from the
/// attach pose, ODE's README): theta is atan2(x, -z), unwrapped onto the
/// branch of state.theta, since a joint's own angle counts from the pose it
/// was attached in and theta is not confined to one turn. Trap (thetadot
/// from the orbit, ODE's README): thetadot is the rate of that same theta,
/// (r x v) / |r|^2, so that both describe one motion of the bob's centre.
inline void read_pendulum(double x, double z, double vx, double vz, PlanarState& state) {
  const double wrapped = std::atan2(x, -z);
  constexpr double kTurn = 2.0 * std::numbers::pi;
  state.theta = wrapped + kTurn * std::round((state.theta - wrapped) / kTurn);
  state.thetadot = (x * vz - z * vx) / (x * x + z * z);
}

}  // namespace modalbench
