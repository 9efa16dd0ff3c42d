// The pendulum-spring-cart of docs/model.md: parameters, state, the
// nonlinear equations of motion, the linearised matrices and the energy.
// Names and units are those of docs/model.md (SI, theta in radians).
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace modalbench {

/// Physical parameters, SI units. Defaults are the paper's point mass.
struct Parameters {
  double m1 = 4.0;          ///< bob mass, kg
  double m2 = 6.0;          ///< cart mass, kg
  double k = 100.0;         ///< spring stiffness, N/m
  double L = 0.4;           ///< pendulum length (pivot to bob centre), m
  double a = 0.2;           ///< pivot to spring attachment, m
  double g = 9.81;          ///< gravity, m/s^2
  double bob_radius = 0.0;  ///< bob sphere radius r, m (0: point mass)

  friend bool operator==(const Parameters&, const Parameters&) = default;
};

/// The state in generalised coordinates: theta (rad, positive swings the bob
/// towards +x), x (m, cart displacement from the relaxed-spring position) and
/// their rates.
struct State {
  double theta = 0.0;
  double x = 0.0;
  double thetadot = 0.0;
  double xdot = 0.0;

  friend bool operator==(const State&, const State&) = default;
};

/// Generalised accelerations (or any pair in (theta, x) order).
struct Accelerations {
  double theta = 0.0;
  double x = 0.0;
};

// The equations of motion are inline: integrators and the cost floor call
// them several times a step, and the optimiser must see them where they are
// used (out of line, every stage was an opaque call: 1.4 times slower).

/// Bob inertia about its own centre, 2/5 m1 r^2 (kg m^2).
inline double bob_inertia_cm(const Parameters& p) {
  return 0.4 * p.m1 * p.bob_radius * p.bob_radius;
}

/// Pendulum inertia about the pivot, I = m1 L^2 + Icm (kg m^2).
inline double pivot_inertia(const Parameters& p) { return p.m1 * p.L * p.L + bob_inertia_cm(p); }

/// Spring elongation x - a sin(theta), m (the spring stays horizontal).
inline double spring_elongation(const Parameters& p, double theta, double x) {
  return x - p.a * std::sin(theta);
}

/// The nonlinear equations of motion solved for (thetaddot, xddot).
inline Accelerations accelerations(const Parameters& p, double theta, double x) {
  const double s = std::sin(theta);
  const double c = std::cos(theta);
  const double e = x - p.a * s;
  return {(-p.m1 * p.g * p.L * s + p.k * p.a * c * e) / pivot_inertia(p), -p.k * e / p.m2};
}

/// Time derivative of the accelerations along the motion (thetadddot,
/// xdddot); used for high-order Hermite interpolation of the reference.
Accelerations jerk(const Parameters& p, const State& s);

/// Time derivative of the 4-state: (thetadot, xdot, thetaddot, xddot).
inline State derivative(const Parameters& p, const State& s) {
  const Accelerations acc = accelerations(p, s.theta, s.x);
  return {s.thetadot, s.xdot, acc.theta, acc.x};
}

/// Kinetic energy T = 1/2 I thetadot^2 + 1/2 m2 xdot^2, J.
double kinetic_energy(const Parameters& p, const State& s);

/// Potential energy U = m1 g L (1 - cos theta) + 1/2 k (x - a sin theta)^2, J.
double potential_energy(const Parameters& p, const State& s);

/// Total energy T + U, J.
double energy(const Parameters& p, const State& s);

/// Linearised mass matrix M = diag(I, m2).
Eigen::Matrix2d mass_matrix(const Parameters& p);

/// Linearised stiffness matrix K = [[m1 g L + k a^2, -k a], [-k a, k]].
Eigen::Matrix2d stiffness_matrix(const Parameters& p);

}  // namespace modalbench
