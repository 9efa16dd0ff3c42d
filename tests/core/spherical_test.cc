// The spherical system (docs/model.md, section 10): its equations against
// the planar ones in the plane, its energy and kinetic energy, its three
// linear modes against an independent eigen-solve, its nonlinear reference
// and the swing plane's precession.
#include "core/spherical.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "core/metrics.h"
#include "core/modal.h"
#include "core/reference.h"
#include "scenarios/scenario.h"
#include "tests/support.h"

// GCC 12 sees a State's small_vector move, inlined into a vector's growth,
// as reading past its inline buffer (it does not: the buffer holds the six
// values).
#pragma GCC diagnostic ignored "-Wstringop-overread"

namespace modalbench {
namespace {

using testing::kDeg;

Parameters ball(Parameters p) {
  p.joint = Joint::kBall;
  return p;
}

Parameters paper_with_bob() {
  Parameters p;
  p.bob_radius = 0.01;
  return p;
}

// Planar states and the spherical ones with phi = phidot = 0.
const std::array<PlanarState, 4> kPlanarStates = {{
    {5 * kDeg, 0.02, 0.0, 0.0},
    {-40 * kDeg, -0.1, 1.3, -0.4},
    {80 * kDeg, 0.3, -2.0, 0.7},
    {0.0, 0.0, 0.0, 0.0},
}};

State in_ball(const PlanarState& s) { return {s.theta, 0.0, s.x, s.thetadot, 0.0, s.xdot}; }

TEST(SphericalTest, ReducesToThePlanarEquationsInThePlane) {
  Parameters damped_forced = paper_with_bob();
  damped_forced.c_theta = 0.3;
  damped_forced.c_x = 1.5;
  damped_forced.F0 = 2.0;
  damped_forced.Omega = 4.0;
  for (const Parameters& planar : {paper_with_bob(), damped_forced}) {
    const Parameters p = ball(planar);
    for (const PlanarState& s : kPlanarStates) {
      const double t = 0.7;
      const PlanarState d = derivative(planar, s, t);
      const State b = derivative(p, in_ball(s), t);
      const double scale = 1.0 + std::abs(d.thetadot) + std::abs(d.xdot);
      EXPECT_NEAR(b.qdot(0), d.thetadot, 1e-15 * scale);
      EXPECT_EQ(b.qdot(1), 0.0);
      EXPECT_NEAR(b.qdot(2), d.xdot, 1e-15 * scale);
      EXPECT_EQ(b.q(0), d.theta);
      EXPECT_EQ(b.q(2), d.x);
      EXPECT_NEAR(energy(p, in_ball(s)), energy(planar, s), 1e-15 * (1.0 + energy(planar, s)));
      EXPECT_NEAR(damping_power(p, in_ball(s)), damping_power(planar, s), 1e-15 * scale);
      // The exact jerk against the planar chain rule.
      const Accelerations j = jerk(planar, s, t);
      const std::array<double, 3> jb = spherical_jerk(p, in_ball(s), t);
      const double jscale = 1.0 + std::abs(j.theta) + std::abs(j.x);
      EXPECT_NEAR(jb[0], j.theta, 1e-14 * jscale);
      EXPECT_EQ(jb[1], 0.0);
      EXPECT_NEAR(jb[2], j.x, 1e-14 * jscale);
    }
  }
}

TEST(SphericalTest, JerkIsTheAccelerationsRateOutOfThePlane) {
  // Central differences of the accelerations along the motion: the
  // autodiff jerk agrees to their truncation (~h^2).
  Parameters p = ball(paper_with_bob());
  p.c_theta = 0.2;
  p.F0 = 1.0;
  p.Omega = 3.0;
  const State s{30 * kDeg, 20 * kDeg, 0.05, 0.4, -0.7, 0.2};
  const std::array<double, 3> j = spherical_jerk(p, s, 0.3);
  const double h = 1e-5;
  const auto moved = [&](double dt) {
    const State d = derivative(p, s, 0.3);
    State m = s;
    for (std::size_t i = 0; i < 6; ++i) m[i] += dt * d[i];
    return derivative(p, m, 0.3 + dt);
  };
  const State ahead = moved(h), behind = moved(-h);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(j[i], (ahead.qdot(i) - behind.qdot(i)) / (2 * h), 1e-6 * (1.0 + std::abs(j[i])));
  }
}

TEST(SphericalTest, KineticEnergyIsTheBobsFromItsVelocity) {
  // Independently of the coordinates' T: the bob's direction u by finite
  // differences along the rates, T = 1/2 (m1 L^2 + Icm) |du/dt|^2 (zero spin:
  // omega = u x du/dt, |omega| = |du/dt|) + 1/2 m2 xdot^2.
  const Parameters p = ball(paper_with_bob());
  for (const State& s : {State{30 * kDeg, 20 * kDeg, 0.05, 0.4, -0.7, 0.2},
                         State{-70 * kDeg, 50 * kDeg, -0.1, -1.1, 0.3, 0.0},
                         State{10 * kDeg, -80 * kDeg, 0.0, 2.0, 0.5, -0.3}}) {
    const double h = 1e-6;
    State ahead = s, behind = s;
    for (std::size_t i = 0; i < 3; ++i) {
      ahead.q(i) += h * s.qdot(i);
      behind.q(i) -= h * s.qdot(i);
    }
    const std::array<double, 3> ua = bob_direction(ahead), ub = bob_direction(behind);
    double speed2 = 0.0;
    for (std::size_t i = 0; i < 3; ++i) speed2 += std::pow((ua[i] - ub[i]) / (2 * h), 2);
    const double expected =
        0.5 * (p.m1 * p.L * p.L + bob_inertia_cm(p)) * speed2 + 0.5 * p.m2 * s.xdot() * s.xdot();
    EXPECT_NEAR(kinetic_energy(p, s), expected, 1e-9 * expected);
    const std::array<double, 3> rate = bob_direction_rate(s);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(rate[i], (ua[i] - ub[i]) / (2 * h), 1e-8);
  }
}

TEST(SphericalTest, ThreeModesAgainstAnIndependentEigenSolve) {
  for (Parameters planar : {Parameters{}, paper_with_bob()}) {
    const Parameters p = ball(planar);
    const double inertia = pivot_inertia(p);
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero(), k = Eigen::Matrix3d::Zero();
    m.diagonal() << inertia, inertia, p.m2;
    k << p.m1 * p.g * p.L + p.k * p.a * p.a, 0, -p.k * p.a, 0, p.m1 * p.g * p.L, 0, -p.k * p.a, 0,
        p.k;
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix3d> solver(k, m);
    const ModalSolution modes = solve_modes(p);
    ASSERT_EQ(modes.count(), 3);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(modes.eigenvalues(i), solver.eigenvalues()(i), 1e-12 * solver.eigenvalues()(i));
      Eigen::Vector3d v = solver.eigenvectors().col(i);
      v /= std::abs(v(0)) > 1e-9 ? v(0) : v(1);
      for (int r = 0; r < 3; ++r) EXPECT_NEAR(modes.shapes(r, i), v(r), 1e-10);
    }
    // phi's mode: omega_phi^2 = m1 g L / I, between the planar two, (0, 1, 0).
    EXPECT_DOUBLE_EQ(modes.omega(1), phi_omega(p));
    EXPECT_DOUBLE_EQ(phi_omega(p), std::sqrt(p.m1 * p.g * p.L / inertia));
    EXPECT_EQ(modes.shapes.col(1), Eigen::Vector3d(0.0, 1.0, 0.0));
    // The in-plane modes are the planar system's, to the bit.
    const ModalSolution two = solve_modes(planar);
    EXPECT_EQ(modes.omega(0), two.omega(0));
    EXPECT_EQ(modes.omega(2), two.omega(1));
    EXPECT_EQ(modes.ratio(0), two.ratio(0));
    EXPECT_EQ(modes.ratio(2), two.ratio(1));
  }
  EXPECT_NEAR(phi_omega(ball(paper_with_bob())), 4.9517, 1e-4);
}

TEST(SphericalTest, DampedModesOfTheSixBySixSystem) {
  Parameters p = ball(paper_with_bob());
  p.c_theta = 0.05;
  p.c_x = 0.5;
  const DampedModes d = solve_damped_modes(p);
  ASSERT_EQ(d.count(), 3);
  // Every eigenpair satisfies A v = lambda v of the whole 6 x 6 matrix.
  for (int k = 0; k < 6; ++k) {
    const Eigen::VectorXcd residual =
        d.state_matrix.cast<std::complex<double>>() * d.eigenvectors.col(k) -
        d.eigenvalues(k) * d.eigenvectors.col(k);
    EXPECT_LT(residual.norm(), 1e-12 * std::abs(d.eigenvalues(k)));
  }
  // phi's: I phi'' + c phi' + m1 g L phi = 0.
  const double w = phi_omega(p);
  EXPECT_NEAR(d.omega(1), w, 1e-12 * w);
  EXPECT_NEAR(d.damping_ratio(1), p.c_theta / (2 * pivot_inertia(p) * w), 1e-12);
  // The damped response starts at its initial state and decays.
  const State s0{5 * kDeg, 3 * kDeg, 0.02, 0.0, 0.1, 0.0};
  const ModalResponse r = linear_response(p, s0);
  ASSERT_TRUE(r.damped.has_value());
  const State at0 = r.state(0.0);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(at0[i], s0[i], 1e-15);
}

TEST(SphericalTest, ReferenceReproducesThePlanarOneInThePlane) {
  const Parameters planar = paper_with_bob();
  const PlanarState s0{5 * kDeg, 0.02, 0.0, 0.0};
  const NonlinearReference two(planar, s0, 10.0);
  const NonlinearReference three(ball(planar), in_ball(s0), 10.0);
  double worst = 0.0;
  for (int i = 0; i <= 1000; ++i) {
    const double t = i * 1e-2;
    const State a = two.state(t), b = three.state(t);
    worst = std::max({worst, std::abs(a.theta() - b.theta()), std::abs(a.x() - b.x()),
                      std::abs(b.q(1)), std::abs(b.qdot(1))});
  }
  EXPECT_LT(worst, 1e-13);  // measured 4e-15, the same 492 steps
}

TEST(SphericalTest, ReferenceConservesEnergyOver100Seconds) {
  for (const char* name : {"spherical", "spherical-large"}) {
    const Scenario s = find_scenario(name);
    ASSERT_EQ(s.parameters.joint, Joint::kBall) << name;
    const NonlinearReference ref(s.parameters, s.initial_state(), 100.0);
    EXPECT_LT(ref.max_relative_energy_error(), 1e-10) << name;
    // Between the nodes as well.
    const double e0 = energy(s.parameters, s.initial_state());
    double worst = 0.0;
    for (int i = 0; i <= 10000; ++i) {
      worst = std::max(worst, std::abs(energy(s.parameters, ref.state(i * 1e-2)) - e0) / e0);
    }
    EXPECT_LT(worst, 1e-10) << name;
    // The spherical start leaves the plane: phi moves.
    EXPECT_GT(std::abs(ref.state(50.0).q(1)), 1e-3) << name;
  }
}

TEST(SphericalTest, LinearResponseMatchesTheReferenceAtATinyAmplitude) {
  const Parameters p = ball(paper_with_bob());
  const double a = 1e-5;
  const State s0{a, 0.6 * a, 0.2 * a, 0.0, 0.5 * a, 0.0};
  const NonlinearReference ref(p, s0, 10.0);
  const ModalResponse lin = linear_response(p, s0);
  EXPECT_FALSE(lin.damped.has_value());
  double worst = 0.0;
  for (int i = 0; i <= 1000; ++i) {
    const State r = ref.state(i * 1e-2), l = lin.state(i * 1e-2);
    for (std::size_t c = 0; c < 3; ++c) worst = std::max(worst, std::abs(r.q(c) - l.q(c)));
  }
  // The nonlinearity is O(a^3) ~ 1e-15 (measured 1.6e-15); a relative error
  // of 1e-9 in any frequency would show as ~1e-13.
  EXPECT_LT(worst, 1e-14);
  EXPECT_GT(worst, 0.0);
}

// The spherical pendulum without spring (k = 0: the cart decouples), on an
// ellipse of semi-axes A (along x) and B (along y), both small: its swing
// plane precesses at (3/8) omega A B in the sense of the motion.
TEST(SphericalTest, SwingPlanePrecessesAtThreeEighthsOmegaAB) {
  Parameters p = ball(paper_with_bob());
  p.k = 0.0;
  const double w = phi_omega(p);
  for (const double b : {0.02, -0.02, 0.04}) {
    const double a = 0.08;
    const State s0{a, 0.0, 0.0, 0.0, b * w, 0.0};
    const NonlinearReference ref(p, s0, 100.0);
    Trajectory tr;
    for (int i = 0; i <= 10000; ++i) {
      tr.t.push_back(i * 1e-2);
      tr.q.push_back(ref.state(i * 1e-2));
    }
    const double expected = 3.0 / 8.0 * w * a * b;
    const double rate = precession_rate(p, tr);
    // The next order is O(A^2) relative: measured 4e-4 (3e-4 for b = 0.04).
    EXPECT_NEAR(rate, expected, 5e-3 * std::abs(expected)) << "b = " << b;
    // L_z is conserved without the spring.
    const double lz = vertical_angular_momentum(p, s0);
    EXPECT_NEAR(vertical_angular_momentum(p, tr.q.back()), lz, 1e-10 * std::abs(lz));
  }
  // A planar trajectory has none.
  Trajectory planar;
  planar.t = {0.0, 1.0};
  planar.q = {PlanarState{}, PlanarState{}};
  EXPECT_TRUE(std::isnan(precession_rate(paper_with_bob(), planar)));
}

TEST(SphericalTest, ValueNamesAreTheCoordinatesThenTheirRates) {
  EXPECT_EQ(value_names(Parameters{}),
            (std::vector<std::string>{"theta", "x", "thetadot", "xdot"}));
  EXPECT_EQ(value_names(ball(Parameters{})),
            (std::vector<std::string>{"theta", "phi", "x", "thetadot", "phidot", "xdot"}));
}

}  // namespace
}  // namespace modalbench
