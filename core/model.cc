#include "core/model.h"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "core/spherical.h"

namespace modalbench {

void not_planar(std::size_t dof) {
  throw std::logic_error(
      fmt::format("a state of {} coordinates met the planar system's equations (theta, x)", dof));
}

std::span<const std::string_view> coordinate_names(const Parameters& p) {
  static constexpr std::string_view kHinge[] = {"theta", "x"};
  static constexpr std::string_view kBall[] = {"theta", "phi", "x"};
  if (p.joint == Joint::kBall) return kBall;
  return kHinge;
}

Accelerations jerk(const Parameters& p, const PlanarState& st, double t) {
  const double s = std::sin(st.theta);
  const double c = std::cos(st.theta);
  const double e = st.x - p.a * s;
  const double edot = st.xdot - p.a * c * st.thetadot;
  // d/dt of the accelerations above, by the chain rule.
  const double theta3 =
      (-p.m1 * p.g * p.L * c * st.thetadot + p.k * p.a * (c * edot - s * st.thetadot * e)) /
      pivot_inertia(p);
  const double x3 = -p.k * edot / p.m2;
  if (!is_damped(p) && !is_forced(p)) return {theta3, x3};
  // The damping's rate -c qddot, with the whole acceleration; the forcing's
  // f Omega cos(Omega t).
  const Accelerations acc = accelerations(p, st, t);
  const double wave = is_forced(p) ? p.Omega * std::cos(p.Omega * t) : 0.0;
  return {theta3 + (p.T0 * wave - p.c_theta * acc.theta) / pivot_inertia(p),
          x3 + (p.F0 * wave - p.c_x * acc.x) / p.m2};
}

double kinetic_energy(const Parameters& p, const PlanarState& s) {
  return 0.5 * pivot_inertia(p) * s.thetadot * s.thetadot + 0.5 * p.m2 * s.xdot * s.xdot;
}

double potential_energy(const Parameters& p, const PlanarState& s) {
  // 1 - cos(theta) written as 2 sin^2(theta/2): the direct form loses all its
  // digits to cancellation at small angles (at 0.01 deg only 8 remain).
  const double half = std::sin(0.5 * s.theta);
  const double e = spring_elongation(p, s.theta, s.x);
  return p.m1 * p.g * p.L * 2.0 * half * half + 0.5 * p.k * e * e;
}

double energy(const Parameters& p, const PlanarState& s) {
  return kinetic_energy(p, s) + potential_energy(p, s);
}

Eigen::Matrix2d mass_matrix(const Parameters& p) {
  Eigen::Matrix2d m;
  m << pivot_inertia(p), 0.0, 0.0, p.m2;
  return m;
}

Eigen::Matrix2d stiffness_matrix(const Parameters& p) {
  Eigen::Matrix2d k;
  k << p.m1 * p.g * p.L + p.k * p.a * p.a, -p.k * p.a, -p.k * p.a, p.k;
  return k;
}

Eigen::Matrix2d damping_matrix(const Parameters& p) {
  Eigen::Matrix2d c;
  c << p.c_theta, 0.0, 0.0, p.c_x;
  return c;
}

Eigen::Vector2d forcing_amplitudes(const Parameters& p) { return {p.T0, p.F0}; }

bool divergent(const PlanarState& s) {
  return !(std::isfinite(s.theta) && std::isfinite(s.x) && std::isfinite(s.thetadot) &&
           std::isfinite(s.xdot)) ||
         std::abs(s.theta) > kDivergenceLimit || std::abs(s.x) > kDivergenceLimit;
}

State derivative(const Parameters& p, const State& s, double t) {
  if (p.joint == Joint::kBall) return spherical_derivative(p, s, t);
  return derivative(p, planar_state(s), t);
}

double kinetic_energy(const Parameters& p, const State& s) {
  if (p.joint == Joint::kBall) return spherical_kinetic_energy(p, s);
  return kinetic_energy(p, planar_state(s));
}

double potential_energy(const Parameters& p, const State& s) {
  if (p.joint == Joint::kBall) return spherical_potential_energy(p, s);
  return potential_energy(p, planar_state(s));
}

double energy(const Parameters& p, const State& s) {
  return kinetic_energy(p, s) + potential_energy(p, s);
}

double damping_power(const Parameters& p, const State& s) {
  if (p.joint == Joint::kBall) return spherical_damping_power(p, s);
  return damping_power(p, planar_state(s));
}

double forcing_power(const Parameters& p, const State& s, double t) {
  // F0 drives the cart in every system; T0 the hinge (refused for the ball).
  const Accelerations f = forcing(p, t);
  return f.theta * s.thetadot() + f.x * s.xdot();
}

bool divergent(const State& s) {
  for (double v : s.values()) {
    if (!std::isfinite(v)) return true;
  }
  for (std::size_t i = 0; i < s.dof(); ++i) {
    if (std::abs(s.q(i)) > kDivergenceLimit) return true;
  }
  return false;
}

}  // namespace modalbench
