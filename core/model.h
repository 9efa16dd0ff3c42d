// The pendulum-spring-cart of docs/model.md: parameters, state, the
// nonlinear equations of motion (with the viscous damping and the harmonic
// forcing of its section 8), the linearised matrices and the energy.
// Names and units are those of docs/model.md (SI, theta in radians).
#pragma once

#include <cassert>
#include <cmath>
#include <cstddef>
#include <span>
#include <string_view>

#include <Eigen/Core>

#include "core/state.h"

namespace modalbench {

/// How the pendulum is held at the pivot (docs/model.md): it sets the
/// system's coordinates.
enum class Joint {
  kHinge,  ///< a hinge about y: the planar system, coordinates (theta, x)
  kBall,   ///< a ball joint: the spherical system, coordinates (theta, phi, x)
};

/// Physical parameters, SI units. Defaults are the paper's point mass.
struct Parameters {
  Joint joint = Joint::kHinge;  ///< the pivot's joint
  double m1 = 4.0;              ///< bob mass, kg
  double m2 = 6.0;              ///< cart mass, kg
  double k = 100.0;             ///< spring stiffness, N/m
  double L = 0.4;               ///< pendulum length (pivot to bob centre), m
  double a = 0.2;               ///< pivot to spring attachment, m
  double g = 9.81;              ///< gravity, m/s^2
  double bob_radius = 0.0;      ///< bob sphere radius r, m (0: point mass)
  // Damping and forcing (docs/model.md, section 8); all 0: the paper's system.
  double c_theta = 0.0;  ///< hinge damping: generalised force -c_theta thetadot, N m s/rad
  double c_x = 0.0;      ///< cart damping: force -c_x xdot, N s/m
  double F0 = 0.0;       ///< force on the cart along +x, F0 sin(Omega t), N
  double T0 = 0.0;       ///< torque on the pendulum, +theta sense, T0 sin(Omega t), N m
  double Omega = 0.0;    ///< the forcing's angular frequency, rad/s

  friend bool operator==(const Parameters&, const Parameters&) = default;
};

/// One member of Parameters, by its name in docs/model.md.
struct ParameterMember {
  const char* name;
  double Parameters::*member;
  bool damping_or_forcing;  ///< section 8's: 0 in the paper's system, absent from older files
};

/// Every member of Parameters in docs/model.md's order: the one list that
/// the results records, their comparisons and an external engine's build
/// request name them by.
inline constexpr ParameterMember kParameterMembers[] = {
    {"m1", &Parameters::m1, false},
    {"m2", &Parameters::m2, false},
    {"k", &Parameters::k, false},
    {"L", &Parameters::L, false},
    {"a", &Parameters::a, false},
    {"g", &Parameters::g, false},
    {"bob_radius", &Parameters::bob_radius, false},
    {"c_theta", &Parameters::c_theta, true},
    {"c_x", &Parameters::c_x, true},
    {"F0", &Parameters::F0, true},
    {"T0", &Parameters::T0, true},
    {"Omega", &Parameters::Omega, true},
};

/// The system's coordinates in its order: (theta, x) for the hinge,
/// (theta, phi, x) for the ball joint. A rate's name is its coordinate's
/// with "dot" after it.
std::span<const std::string_view> coordinate_names(const Parameters& p);

/// The number of the system's coordinates.
inline std::size_t coordinate_count(const Parameters& p) { return coordinate_names(p).size(); }

/// |theta| or |x| beyond this (rad, m), or a value not finite, is divergence
/// (docs/model.md, "Divergence").
inline constexpr double kDivergenceLimit = 1e3;

/// The planar system's state, the view its equations take of a State of its
/// two coordinates: theta (rad, positive swings the bob towards +x), x (m,
/// cart displacement from the relaxed-spring position) and their rates.
struct PlanarState {
  double theta = 0.0;
  double x = 0.0;
  double thetadot = 0.0;
  double xdot = 0.0;

  /// As a State of the coordinates (theta, x).
  operator State() const { return {theta, x, thetadot, xdot}; }

  friend bool operator==(const PlanarState&, const PlanarState&) = default;
};

/// Throws std::logic_error: a state of `dof` coordinates met the planar
/// system's equations.
[[noreturn]] void not_planar(std::size_t dof);

/// The planar view of `s`, a state of two coordinates (theta, x).
inline PlanarState planar_state(const State& s) {
  if (s.dof() != 2) not_planar(s.dof());
  return {s.q(0), s.q(1), s.qdot(0), s.qdot(1)};
}

inline State::operator PlanarState() const { return planar_state(*this); }

/// Whether `s` is divergent: a value not finite, or |theta| or |x| beyond
/// kDivergenceLimit.
bool divergent(const PlanarState& s);

/// Generalised accelerations (or any pair in (theta, x) order).
struct Accelerations {
  double theta = 0.0;
  double x = 0.0;
};

// The equations of motion are inline: integrators and the cost floor call
// them several times a step, and the optimiser must see them where they are
// used.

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

/// The spring's and gravity's part of the accelerations (thetaddot, xddot):
/// the paper's equations, without damping or forcing.
inline Accelerations accelerations(const Parameters& p, double theta, double x) {
  const double s = std::sin(theta);
  const double c = std::cos(theta);
  const double e = x - p.a * s;
  return {(-p.m1 * p.g * p.L * s + p.k * p.a * c * e) / pivot_inertia(p), -p.k * e / p.m2};
}

/// True when the system has damping (c_theta or c_x not 0).
inline bool is_damped(const Parameters& p) { return p.c_theta != 0.0 || p.c_x != 0.0; }

/// True when the system is forced (F0 or T0 not 0).
inline bool is_forced(const Parameters& p) { return p.F0 != 0.0 || p.T0 != 0.0; }

/// The forcing's generalised forces at time t, (T0 sin(Omega t), F0
/// sin(Omega t)) in (N m, N); (0, 0) for an unforced system.
inline Accelerations forcing(const Parameters& p, double t) {
  if (!is_forced(p)) return {0.0, 0.0};
  const double s = std::sin(p.Omega * t);
  return {p.T0 * s, p.F0 * s};
}

/// The nonlinear equations of motion solved for (thetaddot, xddot) at time
/// t: the spring and gravity, the damping of the state's velocities and the
/// forcing at t. Without damping and forcing it returns accelerations(p,
/// theta, x) untouched, so that the paper's system pays nothing for them.
inline Accelerations accelerations(const Parameters& p, const PlanarState& s, double t) {
  const Accelerations a = accelerations(p, s.theta, s.x);
  if (!is_damped(p) && !is_forced(p)) return a;
  const Accelerations f = forcing(p, t);
  return {a.theta + (f.theta - p.c_theta * s.thetadot) / pivot_inertia(p),
          a.x + (f.x - p.c_x * s.xdot) / p.m2};
}

/// Time derivative of the accelerations along the motion (thetadddot,
/// xdddot) at time t, damping and forcing included; used for high-order
/// Hermite interpolation of the reference.
Accelerations jerk(const Parameters& p, const PlanarState& s, double t);

/// Time derivative of the 4-state at time t: (thetadot, xdot, thetaddot, xddot).
inline PlanarState derivative(const Parameters& p, const PlanarState& s, double t) {
  const Accelerations acc = accelerations(p, s, t);
  return {s.thetadot, s.xdot, acc.theta, acc.x};
}

/// The power the damping takes out, -c_theta thetadot^2 - c_x xdot^2, W (<= 0).
inline double damping_power(const Parameters& p, const PlanarState& s) {
  return -p.c_theta * s.thetadot * s.thetadot - p.c_x * s.xdot * s.xdot;
}

/// The power the forcing puts in at time t, T0 sin(Omega t) thetadot + F0
/// sin(Omega t) xdot, W.
inline double forcing_power(const Parameters& p, const PlanarState& s, double t) {
  const Accelerations f = forcing(p, t);
  return f.theta * s.thetadot + f.x * s.xdot;
}

/// Kinetic energy T = 1/2 I thetadot^2 + 1/2 m2 xdot^2, J.
double kinetic_energy(const Parameters& p, const PlanarState& s);

/// Potential energy U = m1 g L (1 - cos theta) + 1/2 k (x - a sin theta)^2, J.
double potential_energy(const Parameters& p, const PlanarState& s);

/// Total energy T + U, J.
double energy(const Parameters& p, const PlanarState& s);

/// Linearised mass matrix M = diag(I, m2).
Eigen::Matrix2d mass_matrix(const Parameters& p);

/// Linearised stiffness matrix K = [[m1 g L + k a^2, -k a], [-k a, k]].
Eigen::Matrix2d stiffness_matrix(const Parameters& p);

/// Damping matrix C = diag(c_theta, c_x).
Eigen::Matrix2d damping_matrix(const Parameters& p);

/// The forcing's amplitudes f = (T0, F0): the linearised system is
/// M q'' + C q' + K q = f sin(Omega t).
Eigen::Vector2d forcing_amplitudes(const Parameters& p);

// Any system's equations, dispatched on p.joint: the planar ones above for
// the hinge, core/spherical.h's for the ball joint. The state holds
// coordinate_names(p).

/// Time derivative of the state at time t: the rates, then the accelerations.
State derivative(const Parameters& p, const State& s, double t);

double kinetic_energy(const Parameters& p, const State& s);
double potential_energy(const Parameters& p, const State& s);
/// Total energy T + U, J.
double energy(const Parameters& p, const State& s);

/// The power the damping takes out, W (<= 0).
double damping_power(const Parameters& p, const State& s);

/// The power the forcing puts in at time t, W.
double forcing_power(const Parameters& p, const State& s, double t);

/// Whether `s` is divergent: a value not finite, or a coordinate beyond
/// kDivergenceLimit.
bool divergent(const State& s);

}  // namespace modalbench
