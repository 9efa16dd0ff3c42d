// The spherical pendulum-spring-cart of docs/model.md, section 10: the
// pendulum on a ball joint at the pivot, coordinates (theta, phi, x) with
// u = (sin theta cos phi, sin phi, -cos theta cos phi) the unit vector from
// the pivot to the bob, the spin about the rod 0. Its equations read a State
// of those three coordinates (core/state.h).
#pragma once

#include <array>
#include <cmath>

#include "core/model.h"
#include "core/state.h"

namespace modalbench {

/// Index of each of the spherical system's coordinates in a State.
namespace spherical {
inline constexpr std::size_t kTheta = 0;
inline constexpr std::size_t kPhi = 1;
inline constexpr std::size_t kX = 2;
}  // namespace spherical

/// The accelerations (thetaddot, phiddot, xddot) of spherical_derivative
/// for any arithmetic type T (double, or an automatic-differentiation
/// number: spherical_jerk differentiates this along the motion).
template <class T>
std::array<T, 3> spherical_accelerations(const Parameters& p, const T& theta, const T& phi,
                                         const T& x, const T& thetadot, const T& phidot,
                                         const T& xdot, const T& t) {
  using std::cos;
  using std::sin;
  const T st = sin(theta);
  const T ct = cos(theta);
  const T sp = sin(phi);
  const T cp = cos(phi);
  const T e = x - p.a * st * cp;
  const double inertia = pivot_inertia(p);
  const double mgl = p.m1 * p.g * p.L;
  // Lagrange's equations divided by the mass matrix diag(I cos^2 phi, I, m2);
  // the damping's generalised forces are -c_theta (cos^2 phi thetadot,
  // phidot), so that it divides out to -c_theta / I on both angles.
  const T thetaddot = 2.0 * sp / cp * phidot * thetadot +
                      (-mgl * st + p.k * p.a * e * ct) / (inertia * cp) -
                      p.c_theta * thetadot / inertia;
  const T phiddot = -sp * cp * thetadot * thetadot -
                    (mgl * ct + p.k * p.a * e * st) * sp / inertia - p.c_theta * phidot / inertia;
  T force = -p.k * e - p.c_x * xdot;
  if (p.F0 != 0.0) force += p.F0 * sin(p.Omega * t);
  return {thetaddot, phiddot, force / p.m2};
}

/// The time derivative at time t: the rates, then (thetaddot, phiddot,
/// xddot) from Lagrange's equations of
///   T = 1/2 I (cos^2 phi thetadot^2 + phidot^2) + 1/2 m2 xdot^2,
///   U = m1 g L (1 - cos theta cos phi) + 1/2 k (x - a sin theta cos phi)^2,
/// the ball joint's damping c_theta on the bob's angular velocity and c_x on
/// the cart, F0 sin(Omega t) on the cart (T0 has no meaning here).
State spherical_derivative(const Parameters& p, const State& s, double t);

/// The accelerations' time derivative along the motion (thetadddot,
/// phidddot, xdddot) at time t, exact: spherical_accelerations
/// differentiated by forward-mode automatic differentiation, every variable
/// moving at its rate (the positions at qdot, the rates at qddot, t at 1).
std::array<double, 3> spherical_jerk(const Parameters& p, const State& s, double t);

/// omega_phi = sqrt(m1 g L / I), rad/s: the out-of-plane mode's natural
/// frequency (phi alone in the linearisation).
inline double phi_omega(const Parameters& p) {
  return std::sqrt(p.m1 * p.g * p.L / pivot_inertia(p));
}

/// The unit vector u from the pivot to the bob, (sin theta cos phi, sin phi,
/// -cos theta cos phi), and its time derivative.
std::array<double, 3> bob_direction(const State& s);
std::array<double, 3> bob_direction_rate(const State& s);

/// The swing plane's azimuth, rad in (-pi/2, pi/2]: the direction of the
/// major axis of the ellipse that the horizontal projection (u_x, u_y) of
/// the bob's direction traces as an isotropic oscillator of frequency
/// omega = phi_omega(p), from its Fradkin tensor A = omega^2 r r^T + v v^T
/// (r = (u_x, u_y), v its rate): 1/2 atan2(2 A_xy, A_xx - A_yy). The
/// ellipse is exact for the linearised free pendulum (k = 0) and constant
/// there; its slow turn is the swing plane's precession (docs/model.md,
/// section 10). Measured from +x towards +y (counter-clockwise from above).
double swing_plane_azimuth(const Parameters& p, const State& s);

/// The vertical component of the pendulum's angular momentum about the
/// pivot, I (u x du/dt)_z (zero spin), kg m^2/s: conserved without the
/// spring (k = 0), exchanged with the spring's moment otherwise.
double vertical_angular_momentum(const Parameters& p, const State& s);

/// Spring elongation x - a sin theta cos phi, m.
double spherical_spring_elongation(const Parameters& p, const State& s);

double spherical_kinetic_energy(const Parameters& p, const State& s);
double spherical_potential_energy(const Parameters& p, const State& s);

/// The power the damping takes out, -c_theta (cos^2 phi thetadot^2 +
/// phidot^2) - c_x xdot^2, W.
double spherical_damping_power(const Parameters& p, const State& s);

}  // namespace modalbench
