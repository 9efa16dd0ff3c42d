#include "core/spherical.h"

#include <cmath>
#include <numbers>
#include <type_traits>

#include <boost/math/differentiation/autodiff.hpp>

namespace modalbench {

using spherical::kPhi;
using spherical::kTheta;
using spherical::kX;

double spherical_spring_elongation(const Parameters& p, const State& s) {
  return s.q(kX) - p.a * std::sin(s.q(kTheta)) * std::cos(s.q(kPhi));
}

State spherical_derivative(const Parameters& p, const State& s, double t) {
  const std::array<double, 3> a = spherical_accelerations<double>(
      p, s.q(kTheta), s.q(kPhi), s.q(kX), s.qdot(kTheta), s.qdot(kPhi), s.qdot(kX), t);
  return {s.qdot(kTheta), s.qdot(kPhi), s.qdot(kX), a[0], a[1], a[2]};
}

std::array<double, 3> spherical_jerk(const Parameters& p, const State& s, double t) {
  namespace ad = boost::math::differentiation;
  const State d = spherical_derivative(p, s, t);
  // Every variable as a function of a time offset tau at tau = 0: its value
  // plus its rate times tau; d/dtau of the accelerations is the jerk.
  const auto tau = ad::make_fvar<double, 1>(0.0);
  using F = std::remove_cvref_t<decltype(tau)>;
  const auto along = [&](double value, double rate) -> F { return value + rate * tau; };
  const std::array<F, 3> a = spherical_accelerations<F>(
      p, along(s.q(kTheta), s.qdot(kTheta)), along(s.q(kPhi), s.qdot(kPhi)),
      along(s.q(kX), s.qdot(kX)), along(s.qdot(kTheta), d.qdot(kTheta)),
      along(s.qdot(kPhi), d.qdot(kPhi)), along(s.qdot(kX), d.qdot(kX)), along(t, 1.0));
  return {a[0].derivative(1), a[1].derivative(1), a[2].derivative(1)};
}

std::array<double, 3> bob_direction(const State& s) {
  const double st = std::sin(s.q(kTheta)), ct = std::cos(s.q(kTheta));
  const double sp = std::sin(s.q(kPhi)), cp = std::cos(s.q(kPhi));
  return {st * cp, sp, -ct * cp};
}

std::array<double, 3> bob_direction_rate(const State& s) {
  const double st = std::sin(s.q(kTheta)), ct = std::cos(s.q(kTheta));
  const double sp = std::sin(s.q(kPhi)), cp = std::cos(s.q(kPhi));
  const double td = s.qdot(kTheta), pd = s.qdot(kPhi);
  return {ct * cp * td - st * sp * pd, cp * pd, st * cp * td + ct * sp * pd};
}

double swing_plane_azimuth(const Parameters& p, const State& s) {
  const std::array<double, 3> u = bob_direction(s);
  const std::array<double, 3> v = bob_direction_rate(s);
  const double w2 = p.m1 * p.g * p.L / pivot_inertia(p);
  const double axx = w2 * u[0] * u[0] + v[0] * v[0];
  const double ayy = w2 * u[1] * u[1] + v[1] * v[1];
  const double axy = w2 * u[0] * u[1] + v[0] * v[1];
  const double azimuth = 0.5 * std::atan2(2.0 * axy, axx - ayy);
  // atan2 in [-pi, pi]: -pi/2 is the same axis as +pi/2.
  return azimuth <= -0.5 * std::numbers::pi ? 0.5 * std::numbers::pi : azimuth;
}

double vertical_angular_momentum(const Parameters& p, const State& s) {
  const std::array<double, 3> u = bob_direction(s);
  const std::array<double, 3> v = bob_direction_rate(s);
  return pivot_inertia(p) * (u[0] * v[1] - u[1] * v[0]);
}

double spherical_kinetic_energy(const Parameters& p, const State& s) {
  const double cp = std::cos(s.q(kPhi));
  const double swing = cp * cp * s.qdot(kTheta) * s.qdot(kTheta) + s.qdot(kPhi) * s.qdot(kPhi);
  return 0.5 * pivot_inertia(p) * swing + 0.5 * p.m2 * s.qdot(kX) * s.qdot(kX);
}

double spherical_potential_energy(const Parameters& p, const State& s) {
  // 1 - cos theta cos phi = 2 sin^2(theta/2) + cos theta 2 sin^2(phi/2):
  // no cancellation at small angles, and the planar form at phi = 0.
  const double ht = std::sin(0.5 * s.q(kTheta));
  const double hp = std::sin(0.5 * s.q(kPhi));
  const double drop = 2.0 * ht * ht + std::cos(s.q(kTheta)) * 2.0 * hp * hp;
  const double e = spherical_spring_elongation(p, s);
  return p.m1 * p.g * p.L * drop + 0.5 * p.k * e * e;
}

double spherical_damping_power(const Parameters& p, const State& s) {
  const double cp = std::cos(s.q(kPhi));
  const double swing = cp * cp * s.qdot(kTheta) * s.qdot(kTheta) + s.qdot(kPhi) * s.qdot(kPhi);
  return -p.c_theta * swing - p.c_x * s.qdot(kX) * s.qdot(kX);
}

}  // namespace modalbench
