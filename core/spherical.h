// The spherical pendulum-spring-cart of docs/model.md, section 10: the
// pendulum on a ball joint at the pivot, coordinates (theta, phi, x) with
// u = (sin theta cos phi, sin phi, -cos theta cos phi) the unit vector from
// the pivot to the bob, the spin about the rod 0. Its equations read a State
// of those three coordinates (core/state.h).
#pragma once

#include "core/model.h"
#include "core/state.h"

namespace modalbench {

/// Index of each of the spherical system's coordinates in a State.
namespace spherical {
inline constexpr std::size_t kTheta = 0;
inline constexpr std::size_t kPhi = 1;
inline constexpr std::size_t kX = 2;
}  // namespace spherical

/// The time derivative at time t: the rates, then (thetaddot, phiddot,
/// xddot) from Lagrange's equations of
///   T = 1/2 I (cos^2 phi thetadot^2 + phidot^2) + 1/2 m2 xdot^2,
///   U = m1 g L (1 - cos theta cos phi) + 1/2 k (x - a sin theta cos phi)^2,
/// the ball joint's damping c_theta on the bob's angular velocity and c_x on
/// the cart, F0 sin(Omega t) on the cart (T0 has no meaning here).
State spherical_derivative(const Parameters& p, const State& s, double t);

/// Spring elongation x - a sin theta cos phi, m.
double spherical_spring_elongation(const Parameters& p, const State& s);

double spherical_kinetic_energy(const Parameters& p, const State& s);
double spherical_potential_energy(const Parameters& p, const State& s);

/// The power the damping takes out, -c_theta (cos^2 phi thetadot^2 +
/// phidot^2) - c_x xdot^2, W.
double spherical_damping_power(const Parameters& p, const State& s);

}  // namespace modalbench
