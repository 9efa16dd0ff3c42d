// Tests of the DART adapter's handling of DART's traps (engines/dart/README.md):
// the scenario's gravity (DART's default is 9.81 whatever the scenario says),
// joint forces set fresh before every World::step (which clears them), the
// zero-inertia bob, no contacts, one DART step per step() and time as
// steps * dt, no allocation while stepping, and its implicit joint damping
// and the forcing.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <span>
#include <string>

#include <gtest/gtest.h>
#include <dart/dynamics/BallJoint.hpp>

#include "bench/run/run.h"
#include "core/integrators.h"
#include "engines/registry.h"
#include "tests/engines/allocation_counter.h"
#include "tests/engines/ball_joint_checks.h"
#include "tests/support.h"

namespace modalbench {
namespace {

using modalbench::testing::info_value;
using modalbench::testing::statistic;

Scenario scenario(const std::string& name, std::initializer_list<Override> overrides = {}) {
  return find_scenario(name, std::span<const Override>(overrides.begin(), overrides.size()));
}

BuildResult build(const Scenario& s, double dt) {
  const EngineVariant ev = find_variant("dart:step");
  return ev.engine->build(s, *ev.variant, dt, {});
}

std::unique_ptr<Simulation> build_or_fail(const Scenario& s, double dt) {
  BuildResult b = build(s, dt);
  EXPECT_TRUE(b.simulation) << b.refusal;
  return std::move(b.simulation);
}

TEST(DartTest, InfoSaysDart612) {
  const BuildResult b = build(scenario("paper"), 1e-3);
  ASSERT_TRUE(b.simulation) << b.refusal;
  EXPECT_EQ(info_value(b.info, "engine_version").rfind("6.12", 0), 0u)
      << info_value(b.info, "engine_version");
  EXPECT_EQ(info_value(b.info, "timestep"), "0.001");
}

// DART's worlds and skeletons default to gravity (0, 0, -9.81), the paper's
// g: only a scenario with another g shows whether the scenario's is used.
// On the Moon's g and on no gravity at all, DART follows core's
// semi-implicit Euler to round-off; with 9.81 in place of 1.62 it would be
// off by far more than the bound after 10 s.
TEST(DartTest, GravityIsTheScenarios) {
  for (const char* g : {"1.62", "0"}) {
    const Scenario s = scenario("paper", {{"g", g}});
    const auto sim = build_or_fail(s, s.dt);
    ASSERT_TRUE(sim);
    EXPECT_LT(testing::max_theta_difference(*sim, s, semi_implicit_euler_step), 1e-13) << g;
  }
}

// World::step clears the joint forces after each step (resetCommand =
// true): the spring is set fresh before every step, from its starting
// state, and nothing of it carries into the next. One step equals core's
// step, and so do the steps after a set_state to another state.
TEST(DartTest, SpringForcesAreThoseOfEachStepsStart) {
  const Scenario s = scenario("paper", {{"thetadot0", "0.3"}, {"xdot0", "-0.1"}});
  const double dt = 1e-3;
  const auto sim = build_or_fail(s, dt);
  ASSERT_TRUE(sim);
  PlanarState expected = s.initial_state();
  for (int i = 0; i < 3; ++i) {
    sim->step();
    expected = semi_implicit_euler_step(s.parameters, expected, dt);
    const PlanarState q = sim->state();
    EXPECT_NEAR(q.theta, expected.theta, 1e-15) << "step " << i;
    EXPECT_NEAR(q.x, expected.x, 1e-15) << "step " << i;
    EXPECT_NEAR(q.thetadot, expected.thetadot, 1e-14) << "step " << i;
    EXPECT_NEAR(q.xdot, expected.xdot, 1e-14) << "step " << i;
  }
  const PlanarState other{-0.2, 0.04, 0.0, 0.0};
  sim->set_state(other);
  sim->step();
  const PlanarState q = sim->state();
  const PlanarState one = semi_implicit_euler_step(s.parameters, other, dt);
  EXPECT_NEAR(q.theta, one.theta, 1e-15);
  EXPECT_NEAR(q.x, one.x, 1e-15);
  EXPECT_NEAR(q.xdot, one.xdot, 1e-14);
}

// The point-mass bob (zero rotational inertia) is modelled right: DART's
// articulated-body algorithm needs only the joint's inertia, m1 L^2 > 0.
TEST(DartTest, ZeroInertiaIsBuiltAndMatchesCoresStep) {
  const Scenario s = scenario("paper-point-mass");
  const auto sim = build_or_fail(s, s.dt);
  ASSERT_TRUE(sim);
  EXPECT_LT(testing::max_theta_difference(*sim, s, semi_implicit_euler_step), 1e-13);
}

// Nothing collides (no collision shapes), and DART takes one step per
// step(): its frame count is the step count, the time is steps * dt.
TEST(DartTest, NoContactsAndOneDartStepPerStep) {
  const double dt = 1e-4;
  const auto sim = build_or_fail(scenario("large-amplitude"), dt);
  ASSERT_TRUE(sim);
  for (int i = 0; i < 30000; ++i) sim->step();
  EXPECT_EQ(statistic(*sim, "dart_contacts"), 0.0);
  EXPECT_EQ(statistic(*sim, "dart_frames"), 30000.0);
  EXPECT_EQ(sim->time(), 30000 * dt);
  sim->set_state(scenario("paper").initial_state());
  EXPECT_EQ(sim->time(), 0.0);
  EXPECT_EQ(statistic(*sim, "dart_frames"), 0.0);
}

// With no contacts, World::step allocates nothing (measured: 0 operator new
// in 1000 steps, and none in engine_steps): any allocation while stepping
// would be the adapter's. The first step is left out (anything set up
// lazily).
TEST(DartTest, StepAndReadBackAllocateNothing) {
  const auto sim = build_or_fail(scenario("paper"), 1e-3);
  ASSERT_TRUE(sim);
  sim->step();
  const long before = testing::allocations();
  double sum = 0.0;
  for (int i = 0; i < 1000; ++i) {
    sim->step();
    sum += sim->state().theta() + sim->time();
  }
  sim->engine_steps(1000);
  EXPECT_EQ(testing::allocations() - before, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

// ---------------------------------------------------------------------------
// Damping and forcing
// ---------------------------------------------------------------------------

// DART folds joint damping into its articulated-body recursion implicitly
// (h c added to the projected articulated inertia, the damping force -c v of
// the starting velocity): the new velocities are (M v + h f) / (M + h C),
// core's semi_implicit_euler_implicit_damping_step; the forcing is that of
// the step's start, set with the spring before World::step. Five steps of
// 1e-2 s from a moving state with both dampers and both forcings.
TEST(DartTest, JointDampingIsImplicitAndTheForcingThatOfTheStepsStart) {
  const Scenario s = scenario("forced", {{"T0", "0.3"}, {"dt", "0.01"}});
  const auto sim = build_or_fail(s, s.dt);
  ASSERT_TRUE(sim);
  const double implicit = testing::one_step_difference(*sim, s.parameters, s.dt, 5,
                                                       semi_implicit_euler_implicit_damping_step);
  const double explicit_ =
      testing::one_step_difference(*sim, s.parameters, s.dt, 5, semi_implicit_euler_step);
  EXPECT_LT(implicit, 1e-14);  // measured: 0, bit for bit
  EXPECT_GT(explicit_, 1e-6);  // measured: 5.2e-5
  EXPECT_EQ(find_variant("dart:step").variant->damping, DampingScheme::kImplicit);
}

// Over `damped` and `forced` (shortened to 5 s), DART follows core's
// implicit-damping step within its scheme tolerance, and not the
// explicit-damping one. (Its time is steps * dt, so core's step at k dt is
// at the engine's own time.) Measured: 2.8e-15 rad on both from the
// implicit step; 1.0e-4 and 4.8e-5 rad from the explicit one.
TEST(DartTest, FollowsTheImplicitDampingStepOnDampedAndForced) {
  const double tolerance = find_variant("dart:step").variant->checks.scheme_tolerance;
  for (const char* name : {"damped", "forced"}) {
    const Scenario s = scenario(name, {{"duration", "5"}});
    const auto implicit = build_or_fail(s, s.dt);
    const auto explicit_ = build_or_fail(s, s.dt);
    ASSERT_TRUE(implicit && explicit_);
    const double a =
        testing::max_theta_difference(*implicit, s, semi_implicit_euler_implicit_damping_step);
    const double b = testing::max_theta_difference(*explicit_, s, semi_implicit_euler_step);
    EXPECT_LT(a, tolerance) << name;
    EXPECT_GT(b, 100 * tolerance) << name;
  }
}

TEST(DartTest, InfoSaysHowDampingAndForcingAreBuilt) {
  const BuildResult forced = build(scenario("forced"), 1e-3);
  ASSERT_TRUE(forced.simulation) << forced.refusal;
  EXPECT_EQ(info_value(forced.info, "joint_damping").rfind("revolute 0.1, prismatic 1", 0), 0u)
      << info_value(forced.info, "joint_damping");
  EXPECT_NE(info_value(forced.info, "forcing").find("step's start"), std::string::npos);
  const BuildResult paper = build(scenario("paper"), 1e-3);
  EXPECT_EQ(info_value(paper.info, "forcing"), "none");
}

}  // namespace
}  // namespace modalbench

namespace modalbench {
namespace {

// DART's own frame count: one World::step, one forward dynamics, per step,
// from set_state() (World::reset).
TEST(DartTest, DynamicsEvaluationsAreOneWorldStepPerStep) {
  const auto sim = build_or_fail(scenario("damped"), 1e-3);
  ASSERT_TRUE(sim);
  for (int i = 0; i < 300; ++i) sim->step();
  EXPECT_EQ(testing::statistic(*sim, "dynamics_evaluations"), 300.0);
  sim->set_state(scenario("damped").initial_state());
  EXPECT_EQ(testing::statistic(*sim, "dynamics_evaluations"), 0.0);
}

// ---------------------------------------------------------------------------
// The ball joint (the spherical system, Joint::kBall): DART's BallJoint,
// the exponential map of the body's rotation in its positions and the
// body-frame angular velocity in its velocities.
// ---------------------------------------------------------------------------

namespace ball = testing::ball;

TEST(DartBallTest, StateReadsBack) {
  const auto sim = ball::build("dart:step", ball::spherical(), 1e-3);
  ASSERT_TRUE(sim);
  EXPECT_EQ(sim->state().dof(), 3u);
  const State pose{0.4, -0.3, 0.03, -0.8, 0.5, 0.2};
  sim->set_state(pose);
  const State back = sim->state();
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(back[i], pose[i], 1e-14) << i;
  EXPECT_LT(std::abs(sim->spin()), 1e-15);
}

// Trap (the BallJoint's approximate exponential, README): DART 6.12's
// exponential map (BallJoint::convertToRotation, math::expMapRot) is
// exact for a rotation of 1e-3 rad but turns a rotation of h = 1e-4 rad by
// h + h^3 / 6: below some threshold it takes a truncated series.
TEST(DartBallTest, ExponentialMapIsApproximateForSmallRotations) {
  for (const double h : {1e-3, 1e-4}) {
    const Eigen::Matrix3d r =
        ::dart::dynamics::BallJoint::convertToRotation(Eigen::Vector3d(0.0, h, 0.0));
    const double angle = std::atan2(r(0, 2), r(0, 0));
    if (h == 1e-3) {
      EXPECT_NEAR(angle, h, 1e-18);
    } else {
      EXPECT_NEAR(angle - h, h * h * h / 6.0, 1e-20);
    }
  }
}

// So from a planar start the ball run is not the hinge's to round-off, as
// it is in MuJoCo: each step's turn, |omega| dt below 4.3e-4 rad here, is
// h + h^3 / 6, 1.7e-8 rad over 10 s (twice Simbody's semi-explicit Euler's
// quaternion step, -h^3 / 12). phi stays exactly 0.
TEST(DartBallTest, PlanarStartIsTheHingeRunToTheExponentialsError) {
  const ball::PlanarStartDifference d = ball::ball_vs_hinge("dart:step");
  EXPECT_GT(d.theta, 1e-8);
  EXPECT_LT(d.theta, 3e-8);
  EXPECT_EQ(d.phi, 0.0);
}

// First order (error at 2 s, dt 2e-3, 1e-3, 5e-4: 1.20e-4, 5.98e-5, 2.98e-5).
TEST(DartBallTest, ConvergesAtFirstOrder) {
  const std::vector<double> e =
      ball::errors_at("dart:step", ball::spherical(), {2e-3, 1e-3, 5e-4}, 2.0);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_NEAR(e[0] / e[1], 2.0, 0.1);
  EXPECT_NEAR(e[1] / e[2], 2.0, 0.1);
}

// The rotation turns about the new angular velocity itself, which keeps
// omega . u: largest |spin| 3.4e-15 rad/s on spherical, 7.7e-14 on
// spherical-large.
TEST(DartBallTest, SpinStaysZero) {
  EXPECT_LT(ball::max_spin("dart:step", ball::spherical()), 1e-14);
  EXPECT_LT(ball::max_spin("dart:step", ball::spherical_large()), 1e-12);
}

// From a phi-only start of 3 deg, the period of phi is the exact 1.269124 s
// short by the symplectic Euler's phase error omega_phi^2 dt^2 / 24
// (measured -1.024e-6).
TEST(DartBallTest, OutOfPlanePeriod) {
  const double w = ball::omega_phi(ball::spherical().parameters);
  EXPECT_NEAR(ball::phi_period_error("dart:step"), -w * w * 1e-6 / 24.0, 2e-8);
}

// World::step is core's semi-implicit Euler on the hinge; on the ball it
// is not core's general semi_implicit_euler_step in (theta, phi): it steps
// the body-frame angular velocity, then turns the rotation by it (symplectic
// Euler on the rotation group). 1.7e-8 rad apart from a planar start (the
// exponential's error), 6.7e-6 on spherical and 3.0e-3 on spherical-large.
TEST(DartBallTest, StepIsNotCoreSieInThetaPhi) {
  EXPECT_LT(ball::difference_from_core_sie("dart:step", ball::spherical(5.0, 0.0)), 3e-8);
  const double apart = ball::difference_from_core_sie("dart:step", ball::spherical());
  EXPECT_GT(apart, 3e-6);
  EXPECT_LT(apart, 1e-5);
}

// The ball's spring (an external force set before every step) and its
// read-back allocate nothing (the first step left out, as for the hinge).
TEST(DartBallTest, StepAndReadBackAllocateNothing) {
  const auto sim = ball::build("dart:step", ball::spherical(), 1e-3);
  ASSERT_TRUE(sim);
  sim->step();
  const long before = testing::allocations();
  double sum = 0.0;
  for (int i = 0; i < 1000; ++i) {
    sim->step();
    sum += sim->state().q(1) + sim->spin() + sim->time();
  }
  sim->engine_steps(1000);
  EXPECT_EQ(testing::allocations() - before, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

// F0 on the cart (2 N at 5 rad/s) at the step's start, as on the hinge:
// 1.1e-4 rad rms in theta, 9.1e-5 in phi from the forced reference.
TEST(DartBallTest, ForcingOnTheCart) {
  const ball::RunSummary r = ball::run_summary("dart:step", ball::spherical_forced());
  EXPECT_LT(std::max(r.rms_theta, r.rms_phi), 2.2e-4);
}

TEST(DartBallTest, RefusesT0AndAPointMass) {
  Scenario forced = ball::spherical();
  forced.parameters.T0 = 0.1;
  forced.parameters.Omega = 5.0;
  BuildResult b = build(forced, 1e-3);
  EXPECT_FALSE(b.simulation);
  EXPECT_NE(b.refusal.find("spin about the rod"), std::string::npos) << b.refusal;
  Scenario point = ball::spherical();
  point.parameters.bob_radius = 0.0;
  b = build(point, 1e-3);
  EXPECT_FALSE(b.simulation);
  EXPECT_NE(b.refusal.find("BallJoint"), std::string::npos) << b.refusal;
}

// At dt 1e-3 against core's equations under RK4 at 1e-5 (printed; bounds
// about twice the measured): rms theta 1.09e-4, phi 9.26e-5 rad on
// spherical, 8.22e-4 and 6.14e-4 on spherical-large, 3.98e-5 and 3.46e-5 on
// spherical-damped; energy drift 2.3e-3 and 2.6e-3.
TEST(DartBallTest, RunsTheSphericalScenarios) {
  const ball::RunSummary small = ball::run_summary("dart:step", ball::spherical());
  const ball::RunSummary large = ball::run_summary("dart:step", ball::spherical_large());
  const ball::RunSummary damped = ball::run_summary("dart:step", ball::spherical_damped());
  EXPECT_LT(std::max(small.rms_theta, small.rms_phi), 2.2e-4);
  EXPECT_LT(std::max(large.rms_theta, large.rms_phi), 1.7e-3);
  EXPECT_LT(std::max(damped.rms_theta, damped.rms_phi), 8e-5);
  EXPECT_LT(small.energy_drift, 4.6e-3);
  EXPECT_LT(large.energy_drift, 5.2e-3);
}

}  // namespace
}  // namespace modalbench
