// What the ball-joint tests of the maximal-coordinate engines (ODE, Bullet)
// share: the spherical scenarios built in code, a fine-step reference of
// core's equations, and the measures of a run (RMS errors, energy, spin,
// constraint drift, the ball against the hinge).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/integrators.h"
#include "core/model.h"
#include "core/spherical.h"
#include "engines/registry.h"
#include "scenarios/scenario.h"

namespace modalbench::testing {

/// The built-in `spherical` (theta0 5 deg, phi0 3 deg, x0 0.02 m, 10 s, dt
/// 1e-3 on the `paper` parameters), or another start on its ball joint
/// (theta0 30, phi0 20: `spherical-large`).
inline Scenario spherical_scenario(double theta0_deg = 5.0, double phi0_deg = 3.0, double x0 = 0.02,
                                   double duration = 10.0) {
  Scenario s = find_scenario("spherical");
  EXPECT_EQ(s.parameters.joint, Joint::kBall);
  s.initial.theta0_deg = theta0_deg;
  s.initial.phi0_deg = phi0_deg;
  s.initial.x0 = x0;
  s.duration = duration;
  s.dt = 1e-3;
  return s;
}

/// The same start on the hinge (phi dropped).
inline Scenario hinge_of(Scenario s) {
  s.parameters.joint = Joint::kHinge;
  s.initial.phi0_deg = 0.0;
  s.initial.phidot0 = 0.0;
  return s;
}

/// A state's values (positions, then rates), as the samples of a run hold
/// them. (A std::vector of State trips GCC 12's -Wstringop-overread in
/// boost's small_vector moves, a false alarm.)
using Sample = std::vector<double>;
inline Sample sample(const State& s) { return {s.values().begin(), s.values().end()}; }

/// A run's states at every step (the initial one first), with what was
/// measured along it.
struct BallRun {
  std::vector<Sample> states;
  double max_abs_spin = 0.0;
  double max_pivot_drift = 0.0;  ///< |bob's distance from the pivot - L|, m
  double max_rail_drift = 0.0;   ///< m
};

inline std::unique_ptr<Simulation> build_variant(const std::string& full_name, const Scenario& s,
                                                 double dt, const EngineOptions& options = {}) {
  const EngineVariant ev = find_variant(full_name);
  BuildResult b = ev.engine->build(s, *ev.variant, dt, options);
  EXPECT_TRUE(b.simulation) << full_name << ": " << b.refusal;
  return std::move(b.simulation);
}

/// `full_name` on `s` at `dt` over its duration, read back every step.
inline BallRun run_variant(const std::string& full_name, const Scenario& s, double dt,
                           const EngineOptions& options = {}) {
  BallRun r;
  std::unique_ptr<Simulation> sim = build_variant(full_name, s, dt, options);
  if (!sim) return r;
  const auto steps = static_cast<std::int64_t>(std::llround(s.duration / dt));
  r.states.reserve(static_cast<std::size_t>(steps) + 1);
  r.states.push_back(sample(sim->state()));
  for (std::int64_t i = 0; i < steps; ++i) {
    sim->step();
    r.states.push_back(sample(sim->state()));
    r.max_abs_spin = std::max(r.max_abs_spin, std::abs(sim->spin()));
    if (const auto d = sim->constraint_drift()) {
      r.max_pivot_drift = std::max(r.max_pivot_drift, std::abs(d->pivot));
      r.max_rail_drift = std::max(r.max_rail_drift, std::abs(d->rail));
    }
  }
  return r;
}

/// Core's equations integrated by general::rk4_step at `fine` (1e-5 s),
/// sampled every `dt`: the fine-step reference until core's own nonlinear
/// one serves the spherical system. Its error (dt^4) is far below any
/// first-order engine's at 1e-3.
inline std::vector<Sample> fine_reference(const Scenario& s, double dt, double fine = 1e-5) {
  const auto per_sample = static_cast<std::int64_t>(std::llround(dt / fine));
  const auto samples = static_cast<std::int64_t>(std::llround(s.duration / dt));
  std::vector<Sample> out;
  out.reserve(static_cast<std::size_t>(samples) + 1);
  State x = s.initial_state();
  out.push_back(sample(x));
  std::int64_t k = 0;
  for (std::int64_t i = 0; i < samples; ++i) {
    for (std::int64_t j = 0; j < per_sample; ++j, ++k) {
      x = general::rk4_step(s.parameters, x, fine, static_cast<double>(k) * fine);
    }
    out.push_back(sample(x));
  }
  return out;
}

/// Core's general::semi_implicit_euler_step from the scenario's start, every step.
inline std::vector<Sample> core_semi_implicit_euler(const Scenario& s, double dt) {
  const auto steps = static_cast<std::int64_t>(std::llround(s.duration / dt));
  std::vector<Sample> out;
  out.reserve(static_cast<std::size_t>(steps) + 1);
  State x = s.initial_state();
  out.push_back(sample(x));
  for (std::int64_t i = 0; i < steps; ++i) {
    x = general::semi_implicit_euler_step(s.parameters, x, dt, static_cast<double>(i) * dt);
    out.push_back(sample(x));
  }
  return out;
}

/// The semi-implicit Euler step a ball joint in maximal coordinates or on a
/// quaternion takes: the bob's angular velocity omega (world frame, no
/// spin) and the cart's rate from the forces at the step's start, omega' =
/// omega + dt (tau - c_theta omega) / I, with tau the moments of gravity and
/// the spring about the pivot (the pivot inertia is I across the rod and
/// omega is across it, so no gyroscopic term); then the rod turned by the
/// rotation exp(dt omega') (Rodrigues) and x by dt xdot'. It differs from
/// core's general::semi_implicit_euler_step, which moves theta and phi
/// themselves by dt times their new rates, at dt^2 a step.
struct RotationState {
  double u[3];
  double omega[3];
  double x;
  double xdot;
};

inline RotationState rotation_state(const Parameters& p, const State& s) {
  const double st = std::sin(s.q(0));
  const double ct = std::cos(s.q(0));
  const double sp = std::sin(s.q(1));
  const double cp = std::cos(s.q(1));
  RotationState r{{st * cp, sp, -ct * cp}, {}, s.q(2), s.qdot(2)};
  const double du[3] = {s.qdot(0) * ct * cp - s.qdot(1) * st * sp, s.qdot(1) * cp,
                        s.qdot(0) * st * cp + s.qdot(1) * ct * sp};
  r.omega[0] = r.u[1] * du[2] - r.u[2] * du[1];
  r.omega[1] = r.u[2] * du[0] - r.u[0] * du[2];
  r.omega[2] = r.u[0] * du[1] - r.u[1] * du[0];
  (void)p;
  return r;
}

inline Sample sample_of(const Parameters& p, const RotationState& r) {
  const double b[3] = {p.L * r.u[0], p.L * r.u[1], p.L * r.u[2]};
  const double v[3] = {r.omega[1] * b[2] - r.omega[2] * b[1], r.omega[2] * b[0] - r.omega[0] * b[2],
                       r.omega[0] * b[1] - r.omega[1] * b[0]};
  const double rho2 = b[0] * b[0] + b[2] * b[2];
  const double rho = std::sqrt(rho2);
  return {std::atan2(b[0], -b[2]),
          std::atan2(b[1], rho),
          r.x,
          (b[0] * v[2] - b[2] * v[0]) / rho2,
          (rho2 * v[1] - b[1] * (b[0] * v[0] + b[2] * v[2])) / (rho * (rho2 + b[1] * b[1])),
          r.xdot};
}

inline RotationState rotation_semi_implicit_euler_step(const Parameters& p, const RotationState& r,
                                                       double dt, double t) {
  const double* u = r.u;
  const double e = r.x - p.a * u[0];
  // Moments about the pivot: (L u) x (0, 0, -m1 g) and (a u) x (k e, 0, 0).
  const double w = p.m1 * p.g * p.L;
  const double f = p.k * e * p.a;
  const double tau[3] = {-w * u[1], w * u[0] + f * u[2], -f * u[1]};
  const double inertia = pivot_inertia(p);
  RotationState n = r;
  for (int i = 0; i < 3; ++i)
    n.omega[i] = r.omega[i] + dt * (tau[i] - p.c_theta * r.omega[i]) / inertia;
  double force = -p.k * e - p.c_x * r.xdot;
  if (p.F0 != 0.0) force += p.F0 * std::sin(p.Omega * t);
  n.xdot = r.xdot + dt * force / p.m2;
  n.x = r.x + dt * n.xdot;
  // u' = exp(dt omega') u.
  const double wn =
      std::sqrt(n.omega[0] * n.omega[0] + n.omega[1] * n.omega[1] + n.omega[2] * n.omega[2]);
  if (wn > 0.0) {
    const double k[3] = {n.omega[0] / wn, n.omega[1] / wn, n.omega[2] / wn};
    const double angle = wn * dt;
    const double c = std::cos(angle);
    const double sn = std::sin(angle);
    const double kxu[3] = {k[1] * u[2] - k[2] * u[1], k[2] * u[0] - k[0] * u[2],
                           k[0] * u[1] - k[1] * u[0]};
    const double kdu = k[0] * u[0] + k[1] * u[1] + k[2] * u[2];
    for (int i = 0; i < 3; ++i) n.u[i] = u[i] * c + kxu[i] * sn + k[i] * kdu * (1.0 - c);
  }
  return n;
}

/// rotation_semi_implicit_euler_step from the scenario's start, every step.
inline std::vector<Sample> rotation_semi_implicit_euler(const Scenario& s, double dt) {
  const auto steps = static_cast<std::int64_t>(std::llround(s.duration / dt));
  std::vector<Sample> out;
  out.reserve(static_cast<std::size_t>(steps) + 1);
  RotationState r = rotation_state(s.parameters, s.initial_state());
  out.push_back(sample_of(s.parameters, r));
  for (std::int64_t i = 0; i < steps; ++i) {
    r = rotation_semi_implicit_euler_step(s.parameters, r, dt, static_cast<double>(i) * dt);
    out.push_back(sample_of(s.parameters, r));
  }
  return out;
}

/// RMS of coordinate i's difference between two runs of the same samples.
inline double rms_difference(const std::vector<Sample>& a, const std::vector<Sample>& b,
                             std::size_t i) {
  const std::size_t n = std::min(a.size(), b.size());
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) sum += (a[k][i] - b[k][i]) * (a[k][i] - b[k][i]);
  return std::sqrt(sum / static_cast<double>(n));
}

/// Largest |a_i - b_i| over the samples.
inline double max_difference(const std::vector<Sample>& a, const std::vector<Sample>& b,
                             std::size_t i) {
  const std::size_t n = std::min(a.size(), b.size());
  double m = 0.0;
  for (std::size_t k = 0; k < n; ++k) m = std::max(m, std::abs(a[k][i] - b[k][i]));
  return m;
}

/// Largest |E(t) - E(0)| / E(0) over the samples.
inline double energy_drift(const Parameters& p, const std::vector<Sample>& states) {
  const auto state_of = [](const Sample& v) {
    State x(v.size() / 2);
    std::copy(v.begin(), v.end(), x.values().begin());
    return x;
  };
  const double e0 = energy(p, state_of(states.front()));
  double m = 0.0;
  for (const Sample& v : states) m = std::max(m, std::abs(energy(p, state_of(v)) - e0));
  return m / e0;
}

/// The mean angular frequency of coordinate i from its upward zero
/// crossings (interpolated linearly), rad/s; 0 with fewer than two.
inline double crossing_frequency(const std::vector<Sample>& states, std::size_t i, double dt) {
  std::vector<double> ups;
  for (std::size_t k = 1; k < states.size(); ++k) {
    const double a = states[k - 1][i];
    const double b = states[k][i];
    if (a < 0.0 && b >= 0.0) ups.push_back((static_cast<double>(k - 1) + a / (a - b)) * dt);
  }
  if (ups.size() < 2) return 0.0;
  const double period = (ups.back() - ups.front()) / static_cast<double>(ups.size() - 1);
  return 2.0 * std::numbers::pi / period;
}

/// How far a variant's ball joint is from its hinge on a planar start
/// (phi0 = phidot0 = 0): the largest |theta| and |x| differences and the
/// largest |phi| the ball run reached.
struct BallAgainstHinge {
  double theta = 0.0;
  double x = 0.0;
  double phi = 0.0;
};

inline BallAgainstHinge ball_against_hinge(const std::string& full_name, const Scenario& flat,
                                           const EngineOptions& options = {}) {
  const BallRun ball = run_variant(full_name, flat, flat.dt, options);
  const BallRun hinge = run_variant(full_name, hinge_of(flat), flat.dt, options);
  BallAgainstHinge d;
  const std::size_t n = std::min(ball.states.size(), hinge.states.size());
  EXPECT_GT(n, 1u);
  for (std::size_t k = 0; k < n; ++k) {
    d.theta = std::max(d.theta, std::abs(ball.states[k][0] - hinge.states[k][0]));
    d.x = std::max(d.x, std::abs(ball.states[k][2] - hinge.states[k][1]));
    d.phi = std::max(d.phi, std::abs(ball.states[k][1]));
  }
  return d;
}

/// The largest |error| of coordinate i against the fine reference, at dt.
inline double max_error(const std::string& full_name, const Scenario& s, double dt, std::size_t i,
                        const EngineOptions& options = {}) {
  return max_difference(run_variant(full_name, s, dt, options).states, fine_reference(s, dt), i);
}

/// The spherical start on the `damped` parameters (the issue's
/// `spherical-damped`), or on `forced`'s (damped, F0 on the cart), 10 s.
inline Scenario spherical_from(const std::string& planar, double phi0_deg = 3.0) {
  Scenario s = find_scenario(planar);
  s.parameters.joint = Joint::kBall;
  s.initial.phi0_deg = phi0_deg;
  s.duration = 10.0;
  return s;
}

/// omega_phi = sqrt(m1 g L / I), the out-of-plane mode's frequency.
inline double omega_phi(const Parameters& p) {
  return std::sqrt(p.m1 * p.g * p.L / pivot_inertia(p));
}

}  // namespace modalbench::testing
