// What the adapters of engines in maximal coordinates (ODE, Box2D, Chipmunk,
// Bullet's rigid bodies) share: the pendulum's generalised coordinates read
// back from its bodies, on a hinge and on a ball joint.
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

/// The spherical system's pendulum from the bob's centre b relative to the
/// pivot, z up, and its velocity v: sets q(0) = theta = atan2(b_x, -b_z)
/// (unwrapped onto the branch of state.q(0), as read_pendulum does), q(1) =
/// phi = asin(b_y / |b|), taken as atan2(b_y, rho) with rho = |(b_x, b_z)|,
/// which is the same angle without asin's loss of precision near 90 deg, and
/// their rates from the same b and v (thetadot = (b_x v_z - b_z v_x) / rho^2,
/// the planar formula; phidot = (rho^2 v_y - b_y (b_x v_x + b_z v_z)) /
/// (rho |b|^2)). Trap (rates from the orbit, ODE's README, "Ball joint"): the rates are
/// those of the angles read, so that a drifting |b| (a ball joint held only
/// by its solver) cannot make them disagree. The cart's x and xdot are the
/// caller's.
inline void read_spherical_pendulum(const double b[3], const double v[3], State& state) {
  PlanarState swing{.theta = state.q(0)};
  read_pendulum(b[0], b[2], v[0], v[2], swing);
  const double rho2 = b[0] * b[0] + b[2] * b[2];
  const double rho = std::sqrt(rho2);
  state.q(0) = swing.theta;
  state.qdot(0) = swing.thetadot;
  state.q(1) = std::atan2(b[1], rho);
  state.qdot(1) = (rho2 * v[1] - b[1] * (b[0] * v[0] + b[2] * v[2])) / (rho * (rho2 + b[1] * b[1]));
}

/// The unit vector from the pivot to the bob for (theta, phi): u = (sin theta
/// cos phi, sin phi, -cos theta cos phi); its derivatives along theta and phi,
/// whose combination thetadot u_theta + phidot u_phi is du/dt; and the
/// angular velocity without spin that moves u so, u x du/dt.
struct BallPose {
  double u[3];
  double velocity[3];          ///< of the bob's centre, L du/dt
  double angular_velocity[3];  ///< u x du/dt: perpendicular to the rod, no spin
};

inline BallPose ball_pose(double L, double theta, double phi, double thetadot, double phidot) {
  const double st = std::sin(theta);
  const double ct = std::cos(theta);
  const double sp = std::sin(phi);
  const double cp = std::cos(phi);
  BallPose pose{{st * cp, sp, -ct * cp}, {}, {}};
  const double du[3] = {thetadot * ct * cp - phidot * st * sp, phidot * cp,
                        thetadot * st * cp + phidot * ct * sp};
  const double* u = pose.u;
  for (int i = 0; i < 3; ++i) pose.velocity[i] = L * du[i];
  pose.angular_velocity[0] = u[1] * du[2] - u[2] * du[1];
  pose.angular_velocity[1] = u[2] * du[0] - u[0] * du[2];
  pose.angular_velocity[2] = u[0] * du[1] - u[1] * du[0];
  return pose;
}

/// The spin omega . b / |b|: the angular velocity's part about the rod.
inline double spin_about(const double b[3], const double omega[3]) {
  return (b[0] * omega[0] + b[1] * omega[1] + b[2] * omega[2]) /
         std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
}

}  // namespace modalbench
