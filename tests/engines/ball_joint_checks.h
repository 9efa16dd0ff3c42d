// What the reduced-coordinate engines' tests (MuJoCo, Simbody, DART) check
// of a ball joint on the spherical system (docs/model.md, section 10): the
// built-in spherical scenarios, a fine-step reference (core's derivative under
// core's general RK4 at 1e-5 s), a variant's run against it, the period of
// phi, and the same variant's run beside core's schemes.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/integrators.h"
#include "core/model.h"
#include "core/spherical.h"
#include "engines/engine.h"
#include "engines/registry.h"
#include "scenarios/scenario.h"

namespace modalbench::testing::ball {

/// The built-in `spherical` scenario (the `paper` parameters on the ball
/// joint, 10 s at dt 1e-3), from theta0, phi0 (deg) and x0 (m): by default
/// its own 5 deg, 3 deg and 0.02 m.
inline Scenario spherical(double theta0_deg = 5.0, double phi0_deg = 3.0, double x0 = 0.02) {
  Scenario s = find_scenario("spherical");
  EXPECT_EQ(s.parameters.joint, Joint::kBall);
  s.initial.theta0_deg = theta0_deg;
  s.initial.phi0_deg = phi0_deg;
  s.initial.x0 = x0;
  return s;
}

/// The built-in `spherical-large`: theta0 30 deg, phi0 20 deg.
inline Scenario spherical_large() { return find_scenario("spherical-large"); }

/// The built-in `spherical-damped`: the `damped` scenario's damping (and
/// its 20 s) on the ball joint, phi0 3 deg.
inline Scenario spherical_damped() { return find_scenario("spherical-damped"); }

/// `spherical` forced on the cart: F0 = 2 N at Omega = 5 rad/s (near
/// omega_phi; T0 has no meaning on the ball joint).
inline Scenario spherical_forced() {
  Scenario s = spherical();
  s.name = "spherical-forced";
  s.parameters.F0 = 2.0;
  s.parameters.Omega = 5.0;
  return s;
}

/// The state at every multiple of `dt` up to `duration` (index i at t = i
/// dt), from core's derivative under core's general RK4 at dt / `substeps`.
inline std::vector<State> fine_reference(const Parameters& p, const State& start, double dt,
                                         double duration, int substeps = 100) {
  const auto steps = static_cast<std::int64_t>(std::llround(duration / dt));
  const double h = dt / substeps;
  std::vector<State> out;
  out.reserve(static_cast<std::size_t>(steps) + 1);
  State s = start;
  out.push_back(s);
  for (std::int64_t i = 0; i < steps; ++i) {
    for (int j = 0; j < substeps; ++j) {
      s = general::rk4_step(p, s, h, static_cast<double>(i) * dt + j * h);
    }
    out.push_back(s);
  }
  return out;
}

/// What a run of a ball-joint simulation measures against the reference.
struct RunSummary {
  double rms_theta = 0.0;     ///< rad
  double rms_phi = 0.0;       ///< rad
  double rms_x = 0.0;         ///< m
  double max_theta = 0.0;     ///< largest |theta error|, rad
  double final_error = 0.0;   ///< largest coordinate error at the end
  double energy_drift = 0.0;  ///< largest |E - E0| / E0
  double max_spin = 0.0;      ///< largest |spin| (rad/s)
};

/// Steps `sim` (at the reference's dt, from the reference's start) through
/// `reference` and measures it.
inline RunSummary measure(Simulation& sim, const Parameters& p,
                          const std::vector<State>& reference) {
  sim.set_state(reference.front());
  const double e0 = energy(p, reference.front());
  RunSummary r;
  double st = 0.0;
  double sp = 0.0;
  double sx = 0.0;
  for (std::size_t i = 1; i < reference.size(); ++i) {
    sim.step();
    const State q = sim.state();
    const State& want = reference[i];
    const double dth = q.q(0) - want.q(0);
    const double dph = q.q(1) - want.q(1);
    const double dx = q.q(2) - want.q(2);
    st += dth * dth;
    sp += dph * dph;
    sx += dx * dx;
    r.max_theta = std::max(r.max_theta, std::abs(dth));
    r.energy_drift = std::max(r.energy_drift, std::abs(energy(p, q) - e0) / e0);
    r.max_spin = std::max(r.max_spin, std::abs(sim.spin()));
    if (i + 1 == reference.size()) {
      for (std::size_t k = 0; k < q.values().size(); ++k)
        r.final_error = std::max(r.final_error, std::abs(q[k] - want[k]));
    }
  }
  const auto n = static_cast<double>(reference.size() - 1);
  r.rms_theta = std::sqrt(st / n);
  r.rms_phi = std::sqrt(sp / n);
  r.rms_x = std::sqrt(sx / n);
  return r;
}

inline std::string summary_text(const std::string& variant, const std::string& scenario,
                                const RunSummary& r) {
  return fmt::format(
      "{} on {}: rms theta {:.3e} rad, rms phi {:.3e} rad, rms x {:.3e} m, energy drift "
      "{:.3e}, max |spin| {:.3e} rad/s",
      variant, scenario, r.rms_theta, r.rms_phi, r.rms_x, r.energy_drift, r.max_spin);
}

/// Builds `variant` ("mujoco:euler") on `s` at `dt`; fails the test on a refusal.
inline std::unique_ptr<Simulation> build(const std::string& variant, const Scenario& s, double dt,
                                         const EngineOptions& options = {}) {
  const EngineVariant ev = find_variant(variant);
  BuildResult b = ev.engine->build(s, *ev.variant, dt, options);
  EXPECT_TRUE(b.simulation) << variant << ": " << b.refusal;
  return std::move(b.simulation);
}

/// The largest |theta| and |x| differences between the variant's ball-joint
/// run from a planar start (phi0 = phidot0 = 0) and its hinge run of the
/// same scenario; also the largest |phi| the ball run leaves the plane by.
struct PlanarStartDifference {
  double theta = 0.0;
  double x = 0.0;
  double phi = 0.0;
};

inline PlanarStartDifference ball_vs_hinge(const std::string& variant, double theta0_deg = 5.0) {
  Scenario ball = spherical(theta0_deg, 0.0, 0.02);
  Scenario hinge = ball;
  hinge.parameters.joint = Joint::kHinge;
  const auto b = build(variant, ball, ball.dt);
  const auto h = build(variant, hinge, hinge.dt);
  PlanarStartDifference d;
  if (!b || !h) return d;
  for (std::int64_t i = 0; i < ball.steps(ball.dt); ++i) {
    b->step();
    h->step();
    const State qb = b->state();
    const State qh = h->state();
    d.theta = std::max(d.theta, std::abs(qb.q(0) - qh.q(0)));
    d.x = std::max(d.x, std::abs(qb.q(2) - qh.q(1)));
    d.phi = std::max(d.phi, std::abs(qb.q(1)));
  }
  return d;
}

/// omega_phi = sqrt(m1 g L / I), rad/s.
inline double omega_phi(const Parameters& p) {
  return std::sqrt(p.m1 * p.g * p.L / pivot_inertia(p));
}

/// The exact period of the phi-only swing of amplitude phi0 (rad): with
/// theta = x = 0 the system is a plain pendulum in phi, 4 K(sin(phi0/2)) /
/// omega_phi.
inline double exact_phi_period(const Parameters& p, double phi0) {
  return 4.0 * std::comp_ellint_1(std::sin(0.5 * phi0)) / omega_phi(p);
}

/// The mean period of phi of `sim` from a phi-only start (theta0 = x0 = 0,
/// phi0 deg) over `duration` s: between its first and last upward zero
/// crossings, each interpolated linearly between steps.
inline double measured_phi_period(Simulation& sim, double phi0_deg, double dt, double duration) {
  State start(3);
  start.q(1) = phi0_deg * std::numbers::pi / 180.0;
  sim.set_state(start);
  const auto steps = static_cast<std::int64_t>(std::llround(duration / dt));
  double previous = start.q(1);
  double first = -1.0;
  double last = -1.0;
  int crossings = 0;
  for (std::int64_t i = 1; i <= steps; ++i) {
    sim.step();
    const double phi = sim.state().q(1);
    if (previous < 0.0 && phi >= 0.0) {
      const double t = (static_cast<double>(i) - phi / (phi - previous)) * dt;
      if (crossings == 0) first = t;
      last = t;
      ++crossings;
    }
    previous = phi;
  }
  return crossings > 1 ? (last - first) / (crossings - 1) : 0.0;
}

/// The largest |theta| and |phi| differences of `sim` from `step` (a core
/// scheme of any system) taken beside it from the same start over the run.
template <typename Step>
double max_angle_difference(Simulation& sim, const Scenario& s, double dt, Step step) {
  State q = s.initial_state();
  sim.set_state(q);
  double worst = 0.0;
  for (std::int64_t i = 0; i < s.steps(dt); ++i) {
    const double t = static_cast<double>(i) * dt;
    sim.step();
    q = step(s.parameters, q, dt, t);
    const State e = sim.state();
    worst = std::max({worst, std::abs(e.q(0) - q.q(0)), std::abs(e.q(1) - q.q(1))});
  }
  return worst;
}

/// The largest coordinate error at the end of `duration` s from the
/// scenario's start, at each of `dts`, against the fine reference: for an
/// order estimate (each halving of dt divides it by 2^order).
inline std::vector<double> errors_at(const std::string& variant, const Scenario& s,
                                     const std::vector<double>& dts, double duration) {
  std::vector<double> out;
  for (const double dt : dts) {
    const std::vector<State> ref = fine_reference(s.parameters, s.initial_state(), dt, duration,
                                                  static_cast<int>(std::llround(dt / 1e-5)));
    const auto sim = build(variant, s, dt);
    if (!sim) return out;
    out.push_back(measure(*sim, s.parameters, ref).final_error);
  }
  return out;
}

}  // namespace modalbench::testing::ball

namespace modalbench::testing::ball {

/// The relative error of the period of phi measured on `variant` from a
/// phi-only start of 3 deg (20 s at the scenario's dt) against the exact
/// period of that swing.
inline double phi_period_error(const std::string& variant) {
  const Scenario s = spherical();
  const auto sim = build(variant, s, s.dt);
  if (!sim) return 1.0;
  const double period = measured_phi_period(*sim, 3.0, s.dt, 20.0);
  return period / exact_phi_period(s.parameters, 3.0 * std::numbers::pi / 180.0) - 1.0;
}

/// The largest |theta| or |phi| difference of `variant` from core's
/// general semi-implicit Euler step, taken beside it through `s`.
inline double difference_from_core_sie(const std::string& variant, const Scenario& s) {
  const auto sim = build(variant, s, s.dt);
  if (!sim) return 1.0;
  return max_angle_difference(*sim, s, s.dt,
                              [](const Parameters& p, const State& q, double dt, double t) {
                                return general::semi_implicit_euler_step(p, q, dt, t);
                              });
}

/// The largest |spin| of `variant` through `s`.
inline double max_spin(const std::string& variant, const Scenario& s) {
  const auto sim = build(variant, s, s.dt);
  if (!sim) return 1.0;
  double worst = 0.0;
  for (std::int64_t i = 0; i < s.steps(s.dt); ++i) {
    sim->step();
    worst = std::max(worst, std::abs(sim->spin()));
  }
  return worst;
}

/// Measures `variant` on `s` against the fine reference at the scenario's
/// dt, printing the line the READMEs quote.
inline RunSummary run_summary(const std::string& variant, const Scenario& s) {
  const auto ref = fine_reference(s.parameters, s.initial_state(), s.dt, s.duration);
  const auto sim = build(variant, s, s.dt);
  if (!sim) return {};
  const RunSummary r = measure(*sim, s.parameters, ref);
  std::printf("%s\n", summary_text(variant, s.name, r).c_str());
  return r;
}

}  // namespace modalbench::testing::ball
