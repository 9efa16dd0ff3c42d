#include "core/spherical.h"

#include <cmath>

namespace modalbench {

using spherical::kPhi;
using spherical::kTheta;
using spherical::kX;

double spherical_spring_elongation(const Parameters& p, const State& s) {
  return s.q(kX) - p.a * std::sin(s.q(kTheta)) * std::cos(s.q(kPhi));
}

State spherical_derivative(const Parameters& p, const State& s, double t) {
  const double st = std::sin(s.q(kTheta));
  const double ct = std::cos(s.q(kTheta));
  const double sp = std::sin(s.q(kPhi));
  const double cp = std::cos(s.q(kPhi));
  const double thetadot = s.qdot(kTheta);
  const double phidot = s.qdot(kPhi);
  const double e = s.q(kX) - p.a * st * cp;
  const double inertia = pivot_inertia(p);
  const double mgl = p.m1 * p.g * p.L;
  // Lagrange's equations divided by the mass matrix diag(I cos^2 phi, I, m2);
  // the damping's generalised forces are -c_theta (cos^2 phi thetadot,
  // phidot), so that it divides out to -c_theta / I on both angles.
  const double thetaddot = 2.0 * sp / cp * phidot * thetadot +
                           (-mgl * st + p.k * p.a * e * ct) / (inertia * cp) -
                           p.c_theta * thetadot / inertia;
  const double phiddot = -sp * cp * thetadot * thetadot -
                         (mgl * ct + p.k * p.a * e * st) * sp / inertia -
                         p.c_theta * phidot / inertia;
  double force = -p.k * e - p.c_x * s.qdot(kX);
  if (p.F0 != 0.0) force += p.F0 * std::sin(p.Omega * t);
  return {thetadot, phidot, s.qdot(kX), thetaddot, phiddot, force / p.m2};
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
