// Tests of the Bullet adapter's handling of Bullet's traps (engines/bullet/README.md):
// double precision, one step of exactly dt, damping off, no sleeping, the
// zero-inertia bob, the uncapped joint speeds, the rigid bodies' constraint
// drift, and its options.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bench/run/run.h"
#include "core/error.h"
#include "core/integrators.h"
#include "core/metrics.h"
#include "engines/registry.h"
#include "tests/engines/allocation_counter.h"
#include "tests/engines/ball_joint_support.h"
#include "tests/support.h"

namespace modalbench {
namespace {

using modalbench::testing::info_value;
using modalbench::testing::statistic;

constexpr const char* kVariants[] = {"multibody", "rigidbody"};

Scenario scenario(const std::string& name, std::initializer_list<Override> overrides = {}) {
  return find_scenario(name, std::span<const Override>(overrides.begin(), overrides.size()));
}

BuildResult build(const std::string& variant, const Scenario& s, double dt,
                  const EngineOptions& options = {}) {
  const EngineVariant ev = find_variant("bullet:" + variant);
  return ev.engine->build(s, *ev.variant, dt, options);
}

std::unique_ptr<Simulation> build_or_fail(const std::string& variant, const Scenario& s,
                                          double dt) {
  BuildResult b = build(variant, s, dt);
  EXPECT_TRUE(b.simulation) << variant << ": " << b.refusal;
  return std::move(b.simulation);
}

// Core's semi-implicit Euler over `steps` steps of dt from `s0`.
PlanarState semi_implicit_euler(const Parameters& p, PlanarState s0, double dt,
                                std::int64_t steps) {
  for (std::int64_t i = 0; i < steps; ++i) s0 = semi_implicit_euler_step(p, s0, dt);
  return s0;
}

// The ball joint (README, "Ball joint"): btMultiBody's spherical link and
// btRigidBody's btPoint2PointConstraint. bullet:rigidbody's Gauss-Seidel
// leaves the point-to-point joint far from converged at Bullet's default 10
// iterations (RigidbodyBallJointNeedsIterationsToConverge): its checks of the
// scheme run at 1000, which converge on `spherical`.
const EngineOptions kConvergedBall = {{"iterations", "1000"}};

const EngineOptions& ball_options(const std::string& variant) {
  static const EngineOptions kNone;
  return variant == "rigidbody" ? kConvergedBall : kNone;
}

// The state reads back out of the x-z plane, with no spin, in both variants.
TEST(BulletBallJoint, StateReadsBackOutOfThePlane) {
  const Scenario s = testing::spherical_scenario();
  for (const char* variant : kVariants) {
    const BuildResult b = build(variant, s, s.dt);
    ASSERT_TRUE(b.simulation) << b.refusal;
    Simulation& sim = *b.simulation;
    const State start = s.initial_state();
    ASSERT_EQ(sim.state().dof(), 3u);
    for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(sim.state()[i], start[i], 1e-15) << i;
    const State pose{-0.4, 0.25, -0.03, 0.9, -0.6, 0.1};
    sim.set_state(pose);
    for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(sim.state()[i], pose[i], 1e-14) << variant;
    EXPECT_LT(std::abs(sim.spin()), 1e-15) << variant;
  }
  EXPECT_EQ(info_value(build("multibody", s, s.dt).info, "joint"),
            "spherical link (setupSpherical), quaternion position");
  EXPECT_EQ(info_value(build("rigidbody", s, s.dt).info, "joints"),
            "btPoint2PointConstraint, btSliderConstraint");
}

// On a planar start (phi0 = phidot0 = 0) the ball joint is the hinge, phi
// exactly 0: the spherical link to 7.2e-16 rad (the quaternion's round-off),
// the point-to-point joint at 1000 iterations to 1.6e-14; with damping
// (-c_theta omega against the hinge's joint torque) 3.6e-16 and 9.4e-15.
TEST(BulletBallJoint, OnAPlanarStartTheBallIsTheHinge) {
  Scenario damped = testing::spherical_from("damped", 0.0);
  damped.duration = 5.0;
  for (const char* variant : kVariants) {
    const std::string name = std::string("bullet:") + variant;
    for (const Scenario& flat : {testing::spherical_scenario(5.0, 0.0), damped}) {
      const testing::BallAgainstHinge d =
          testing::ball_against_hinge(name, flat, ball_options(variant));
      EXPECT_EQ(d.phi, 0.0) << name;
      EXPECT_LT(d.theta, 5e-14) << name << " " << flat.name;
      EXPECT_LT(d.x, 5e-14) << name << " " << flat.name;
    }
  }
}

// The error against the fine reference falls as dt (first order): over 2 s
// of `spherical`, 3.79e-4, 1.89e-4, 9.46e-5 rad in theta at dt 2e-3, 1e-3,
// 5e-4 in both (rigidbody at 1000 iterations).
TEST(BulletBallJoint, ErrorFallsAtFirstOrder) {
  const Scenario s = testing::spherical_scenario(5.0, 3.0, 0.02, 2.0);
  for (const char* variant : kVariants) {
    const std::string name = std::string("bullet:") + variant;
    for (std::size_t i : {spherical::kTheta, spherical::kPhi}) {
      const double coarse = testing::max_error(name, s, 2e-3, i, ball_options(variant));
      const double mid = testing::max_error(name, s, 1e-3, i, ball_options(variant));
      const double fine = testing::max_error(name, s, 5e-4, i, ball_options(variant));
      EXPECT_NEAR(coarse / mid, 2.0, 0.05) << name << " " << i;
      EXPECT_NEAR(mid / fine, 2.0, 0.05) << name << " " << i;
    }
  }
}

// Neither takes core's general::semi_implicit_euler_step on the spherical
// system. btMultiBody takes the rotation-group semi-implicit Euler
// (ball_joint_support.h's rotation_semi_implicit_euler_step): the joint
// velocity omega from the forces of the step's start, then the quaternion
// turned by exp(dt omega') (its pQuatUpdateFun): to round-off, 2.7e-15 rad
// over 10 s of `spherical` (1.7e-14 on spherical-large, 2.8e-15 damped,
// 6.5e-16 forced), against 6.7e-6 from core's, which moves theta and phi by
// dt times their new rates (O(dt): 3.4e-6 at dt 5e-4). The rigid bodies take
// it as ODE's dWorldStep does, the bob's centre moving along its tangent and
// pulled back by the ERP: 4.46e-7 from it (falling as dt^2).
TEST(BulletBallJoint, SchemeIsTheRotationSemiImplicitEulerNotCores) {
  for (const Scenario& s : {testing::spherical_scenario(), testing::spherical_scenario(30.0, 20.0),
                            testing::spherical_from("damped"), testing::spherical_from("forced")}) {
    const auto rotation = testing::rotation_semi_implicit_euler(s, 1e-3);
    const testing::BallRun r = testing::run_variant("bullet:multibody", s, 1e-3);
    // Round-off over 10^4 steps: at most 1.7e-14 rad in the angles and
    // 1.1e-13 rad/s in the rates (spherical-large, its rates up to 2 rad/s).
    for (std::size_t i = 0; i < 6; ++i) {
      EXPECT_LT(testing::max_difference(r.states, rotation, i), i < 3 ? 1e-13 : 5e-13)
          << s.name << " " << i;
    }
  }
  const Scenario s = testing::spherical_scenario();
  const testing::BallRun multibody = testing::run_variant("bullet:multibody", s, 1e-3);
  const double to_core =
      testing::max_difference(multibody.states, testing::core_semi_implicit_euler(s, 1e-3), 0);
  EXPECT_GT(to_core, 5e-6);
  EXPECT_LT(to_core, 1e-5);
  const testing::BallRun rigid = testing::run_variant("bullet:rigidbody", s, 1e-3, kConvergedBall);
  const double to_rotation =
      testing::max_difference(rigid.states, testing::rotation_semi_implicit_euler(s, 1e-3), 0);
  EXPECT_GT(to_rotation, 1e-7);
  EXPECT_LT(to_rotation, 6e-7);
}

// The spin about the rod stays 0: btMultiBody's to 2.0e-15 rad/s over 10 s of
// `spherical` (7.2e-14 on spherical-large), the rigid bodies' at 1000
// iterations to 4.4e-12 (1.4e-4 on spherical-large, still unconverged there).
TEST(BulletBallJoint, SpinStaysZero) {
  const Scenario s = testing::spherical_scenario();
  EXPECT_LT(testing::run_variant("bullet:multibody", s, 1e-3).max_abs_spin, 1e-14);
  EXPECT_LT(testing::run_variant("bullet:multibody", testing::spherical_scenario(30.0, 20.0), 1e-3)
                .max_abs_spin,
            5e-13);
  EXPECT_LT(testing::run_variant("bullet:rigidbody", s, 1e-3, kConvergedBall).max_abs_spin, 1e-11);
}

// The out-of-plane mode on a phi-only start: the frequency is the fine
// reference's (omega_phi less the amplitude's phi0^2 / 16) to 1.0e-6, the
// scheme's (omega dt)^2 / 24.
TEST(BulletBallJoint, OutOfPlaneFrequencyIsTheReferences) {
  const Scenario s = testing::spherical_scenario(0.0, 3.0, 0.0);
  const double reference = testing::crossing_frequency(testing::fine_reference(s, 1e-3), 1, 1e-3);
  for (const char* variant : kVariants) {
    const std::string name = std::string("bullet:") + variant;
    const double f = testing::crossing_frequency(
        testing::run_variant(name, s, 1e-3, ball_options(variant)).states, 1, 1e-3);
    EXPECT_LT(std::abs(f / reference - 1.0), 1.5e-6) << name;
  }
}

// Trap (point-to-point rows, README, "Ball joint"): btPoint2PointConstraint's three rows
// are the world's axes; with the bob's inertia about its own centre 2.5e-4
// of m1 L^2, they couple as the rod tilts, and Bullet's Gauss-Seidel (with
// no warm start for joints) converges slowly. At its default 10 iterations,
// over 10 s of `spherical` at dt 1e-3: RMS theta error 1.02e-2 rad (1.09e-4
// at 1000), the bob 1.86e-4 m off its sphere (2.14e-7), the spin 7.1e-4
// rad/s (4.4e-12), and 2.7e-2 rad from the hinge on a planar start. 1000
// iterations agree with 20000 to 7e-14 rad here; on spherical-large 1000
// are still 6.6e-4 rad from 20000.
TEST(BulletBallJoint, RigidbodyBallJointNeedsIterationsToConverge) {
  const Scenario s = testing::spherical_scenario();
  const auto reference = testing::fine_reference(s, 1e-3);
  const testing::BallRun defaults = testing::run_variant("bullet:rigidbody", s, 1e-3);
  const testing::BallRun converged =
      testing::run_variant("bullet:rigidbody", s, 1e-3, kConvergedBall);
  const double rms_default = testing::rms_difference(defaults.states, reference, 0);
  const double rms_converged = testing::rms_difference(converged.states, reference, 0);
  EXPECT_GT(rms_default, 50.0 * rms_converged);
  EXPECT_GT(defaults.max_pivot_drift, 100.0 * converged.max_pivot_drift);
  EXPECT_GT(defaults.max_abs_spin, 1e-4);
  // Converged: ODE's dWorldStep's numbers, which solves the same rows directly.
  const testing::BallRun ode = testing::run_variant("ode:step", s, 1e-3);
  EXPECT_LT(testing::max_difference(converged.states, ode.states, 0), 1e-9);
  EXPECT_GT(
      testing::ball_against_hinge("bullet:rigidbody", testing::spherical_scenario(5.0, 0.0)).theta,
      1e-2);
}

// T0 is refused for the ball joint in both variants, with the reason.
TEST(BulletBallJoint, RefusesTheTorqueT0) {
  Scenario s = testing::spherical_from("forced");
  s.parameters.T0 = 0.5;
  for (const char* variant : kVariants) {
    const BuildResult b = build(variant, s, s.dt);
    EXPECT_FALSE(b.simulation) << variant;
    EXPECT_NE(b.refusal.find("T0"), std::string::npos) << b.refusal;
    EXPECT_NE(b.refusal.find("spin"), std::string::npos) << b.refusal;
    EXPECT_EQ(b.refusal.find('\n'), std::string::npos) << b.refusal;
  }
}

// Damping and forcing (README, Damping and forcing): the forcing's time is
// the step count times dt in engine_steps too, carrying on from the steps
// taken with step(): 1000 steps, then 1000 more of engine_steps, end where
// 2000 steps end, bit for bit, on `forced`.
TEST(BulletTest, EngineStepsCarryTheForcingsClockOn) {
  const Scenario s = scenario("forced");
  for (const char* variant : kVariants) {
    auto a = build_or_fail(variant, s, s.dt);
    auto e = build_or_fail(variant, s, s.dt);
    ASSERT_TRUE(a && e);
    for (int i = 0; i < 2000; ++i) a->step();
    for (int i = 0; i < 1000; ++i) e->step();
    e->engine_steps(1000);
    EXPECT_EQ(e->state(), a->state()) << variant;
    EXPECT_GT(std::abs(a->state().x()), 1e-3) << variant;
  }
}

// The info says how damping and forcing are applied, and only when there is
// some: an undamped, unforced run's info is what it always was.
TEST(BulletTest, InfoSaysHowDampingAndForcingAreApplied) {
  for (const char* variant : kVariants) {
    EXPECT_EQ(info_value(build(variant, scenario("paper"), 1e-3).info, "joint_damping_and_forcing"),
              "<missing>")
        << variant;
    for (const char* name : {"damped", "forced"}) {
      EXPECT_NE(info_value(build(variant, scenario(name), 1e-3).info, "joint_damping_and_forcing")
                    .find("before each step"),
                std::string::npos)
          << variant << " " << name;
    }
  }
}

// The headers and the linked library are Bullet's double build; a float
// build is invisible at dt 1e-3 but shows at 1e-4.
TEST(BulletTest, InfoSaysBullet324InDoublePrecision) {
  for (const char* variant : kVariants) {
    const BuildResult b = build(variant, scenario("paper"), 1e-3);
    ASSERT_TRUE(b.simulation) << b.refusal;
    EXPECT_EQ(info_value(b.info, "engine_version"), "3.24") << variant;
    EXPECT_EQ(info_value(b.info, "precision").rfind("double (btScalar, 8 bytes", 0), 0u)
        << variant << ": " << info_value(b.info, "precision");
    EXPECT_EQ(info_value(b.info, "timestep"), "0.001") << variant;
  }
}

// stepSimulation with its defaults would take a 1/60 s step every 17 calls
// and interpolate in between: one step() must take exactly one Bullet step
// of dt, which moves the state like one semi-implicit Euler step of dt and
// nothing like two steps of dt/2 or none.
TEST(BulletTest, OneStepIsOneStepOfDt) {
  const Scenario s = scenario("paper", {{"thetadot0", "0.3"}, {"xdot0", "-0.1"}});
  const double dt = 1e-3;
  const PlanarState s0 = s.initial_state();
  const PlanarState one = semi_implicit_euler_step(s.parameters, s0, dt);
  const PlanarState halves = semi_implicit_euler(s.parameters, s0, dt / 2, 2);
  for (const char* variant : kVariants) {
    const auto sim = build_or_fail(variant, s, dt);
    ASSERT_TRUE(sim);
    sim->step();
    EXPECT_EQ(sim->time(), dt) << variant;
    EXPECT_EQ(statistic(*sim, "bullet_steps"), 1.0) << variant;
    const PlanarState q = sim->state();
    // Measured: the multibody equals core's step exactly. The rigid bob's
    // centre steps along the tangent of its circle, so its angle advances by
    // atan(thetadot dt), not thetadot dt: -8.8e-12 rad here
    // (-(thetadot dt)^3 / 3); its velocities and the cart are exact.
    const double theta_tol = std::string(variant) == "rigidbody" ? 1e-10 : 1e-15;
    EXPECT_NEAR(q.theta, one.theta, theta_tol) << variant;
    EXPECT_NEAR(q.x, one.x, 1e-15) << variant;
    EXPECT_NEAR(q.thetadot, one.thetadot, 1e-15) << variant;
    EXPECT_NEAR(q.xdot, one.xdot, 1e-15) << variant;
    // Two half steps differ from one step by 5.1e-7 rad: far above the bound.
    EXPECT_GT(std::abs(halves.theta - one.theta), 1e3 * theta_tol) << variant;
  }
}

// time() is steps * dt, not a sum of dt (which drifts by round-off), and
// Bullet takes exactly one step per step().
TEST(BulletTest, TimeIsStepsTimesDt) {
  const double dt = 1e-4;
  for (const char* variant : kVariants) {
    const auto sim = build_or_fail(variant, scenario("paper"), dt);
    ASSERT_TRUE(sim);
    for (int i = 0; i < 30000; ++i) sim->step();
    EXPECT_EQ(sim->time(), 30000 * dt) << variant;
    EXPECT_EQ(statistic(*sim, "bullet_steps"), 30000.0) << variant;
    sim->set_state(scenario("paper").initial_state());
    EXPECT_EQ(sim->time(), 0.0) << variant;
  }
}

// Damping really off: btMultiBody's default 0.04 loses 36 % of the energy
// in 10 s. The energy error stays within semi-implicit Euler's own bounded
// oscillation (2.3e-3 here at dt 1e-3) and ends where that scheme's does.
TEST(BulletTest, NoEnergyLostBeyondTheSchemesOwnOscillation) {
  const Scenario s = scenario("paper");
  Trajectory sie;
  PlanarState q = s.initial_state();
  for (std::int64_t i = 0; i <= s.steps(s.dt); ++i) {
    sie.t.push_back(static_cast<double>(i) * s.dt);
    sie.q.push_back(q);
    q = semi_implicit_euler_step(s.parameters, q, s.dt);
  }
  const EnergyDrift expected = energy_drift(s.parameters, sie);
  for (const char* variant : kVariants) {
    const RunResult r = run(find_variant(std::string("bullet:") + variant), s, {});
    // Measured: final -9.286e-5 (multibody, equal to core's), -9.321e-5
    // (rigidbody); max_abs 2.28174e-3 for all three.
    EXPECT_NEAR(r.energy.final_value, expected.final_value, 1e-6) << variant;
    EXPECT_LT(r.energy.max_abs, 1.001 * expected.max_abs) << variant;
  }
}

// Rigid bodies fall asleep after 2 s below 0.8 m/s and 1 rad/s (this bob
// moves at 0.16 m/s) and then freeze whatever force is applied: after 5 s
// they must still move, and as semi-implicit Euler does.
TEST(BulletTest, RigidBodiesStillMoveAfterFiveSeconds) {
  const Scenario s = scenario("paper");
  const auto sim = build_or_fail("rigidbody", s, 1e-3);
  ASSERT_TRUE(sim);
  for (int i = 0; i < 5000; ++i) sim->step();
  const PlanarState at5 = sim->state();
  for (int i = 0; i < 1000; ++i) sim->step();
  const PlanarState at6 = sim->state();
  EXPECT_GT(std::abs(at6.theta - at5.theta), 1e-2);
  EXPECT_GT(std::abs(at6.x - at5.x), 1e-3);
  const PlanarState expected = semi_implicit_euler(s.parameters, s.initial_state(), 1e-3, 6000);
  EXPECT_NEAR(at6.theta, expected.theta, 1e-6);
  EXPECT_NEAR(at6.x, expected.x, 1e-6);
}

// btRigidBody would take the point-mass bob's zero inertia as infinite: the
// rigidbody variant refuses it, naming bob_radius, and `run` reports the
// refusal; btMultiBody handles it and builds it.
TEST(BulletTest, RigidbodyRefusesZeroInertiaMultibodyBuildsIt) {
  const Scenario s = scenario("paper-point-mass");
  const BuildResult rigid = build("rigidbody", s, s.dt);
  EXPECT_FALSE(rigid.simulation);
  EXPECT_NE(rigid.refusal.find("bob_radius"), std::string::npos) << rigid.refusal;
  EXPECT_THROW(run(find_variant("bullet:rigidbody"), s, {}), RefusedError);

  const auto multi = build_or_fail("multibody", s, s.dt);
  ASSERT_TRUE(multi);
  // Measured: 4e-16 rad over 10 s against core's point-mass step.
  EXPECT_LT(testing::max_theta_difference(*multi, s, semi_implicit_euler_step), 1e-13);
}

// btMultiBody clamps joint speeds to maxCoordinateVelocity (100 by default):
// the adapter removes the cap, so a speed above it is integrated, not cut.
TEST(BulletTest, MultibodyJointSpeedsAreNotCapped) {
  const Scenario s = scenario("paper", {{"thetadot0", "150"}, {"xdot0", "120"}});
  const auto sim = build_or_fail("multibody", s, 1e-4);
  ASSERT_TRUE(sim);
  sim->step();
  const PlanarState expected = semi_implicit_euler_step(s.parameters, s.initial_state(), 1e-4);
  EXPECT_NEAR(sim->state().thetadot(), expected.thetadot, 1e-10);
  EXPECT_NEAR(sim->state().xdot(), expected.xdot, 1e-10);
  EXPECT_NEAR(sim->state().theta(), expected.theta, 1e-12);
}

// The rigid bodies' joints are constraints, kept by the ERP: their drift is
// reported and small; the multibody's joints hold exactly and report none.
TEST(BulletTest, RigidbodyReportsSmallConstraintDrift) {
  const Scenario s = scenario("paper");
  const RunResult rigid = run(find_variant("bullet:rigidbody"), s, {});
  ASSERT_TRUE(rigid.constraint_drift);
  // Measured: pivot 1.66e-7 m at dt 1e-3 (L (thetadot dt)^2 / (2 ERP));
  // rail 0 (the cart's weight is held in the same step it is applied).
  EXPECT_GT(rigid.constraint_drift->pivot, 1e-8);
  EXPECT_LT(rigid.constraint_drift->pivot, 3e-7);
  EXPECT_LT(rigid.constraint_drift->rail, 1e-12);
  RunSettings fine;
  fine.dt = 1e-4;
  const RunResult rigid_fine = run(find_variant("bullet:rigidbody"), s, fine);
  ASSERT_TRUE(rigid_fine.constraint_drift);
  // Measured: 1.66e-9 m at dt 1e-4: it falls as dt^2.
  EXPECT_LT(rigid_fine.constraint_drift->pivot, 3e-9);

  const RunResult multi = run(find_variant("bullet:multibody"), s, {});
  EXPECT_FALSE(multi.constraint_drift);
}

// bullet:rigidbody takes the solver's iterations and ERP, and records them;
// 10 iterations (the default) already give the result of 100.
TEST(BulletTest, RigidbodyOptionsAreRecordedAndTakeEffect) {
  const Scenario s = scenario("paper", {{"duration", "2"}});
  RunSettings defaults;
  RunSettings many;
  many.options = {{"iterations", "100"}};
  RunSettings stiff_erp;
  stiff_erp.options = {{"erp", "0.8"}};
  const EngineVariant ev = find_variant("bullet:rigidbody");
  const RunResult a = run(ev, s, defaults);
  const RunResult b = run(ev, s, many);
  const RunResult c = run(ev, s, stiff_erp);
  EXPECT_EQ(info_value(a.engine_info, "solver_iterations"), "10");
  EXPECT_EQ(info_value(a.engine_info, "erp"), "0.2");
  EXPECT_EQ(info_value(b.engine_info, "solver_iterations"), "100");
  EXPECT_EQ(info_value(c.engine_info, "erp"), "0.8");
  EXPECT_NEAR(a.trajectory.q.back().theta(), b.trajectory.q.back().theta(), 1e-12);
  // A stiffer ERP pulls the bob back onto its circle faster.
  ASSERT_TRUE(a.constraint_drift && c.constraint_drift);
  EXPECT_LT(c.constraint_drift->pivot, 0.5 * a.constraint_drift->pivot);
}

// Bullet allocates nothing in a fixed step of these worlds (no contacts, no
// pairs): any C++ allocation while stepping is the adapter's. The
// statistics() reading is not part of the step and is left out.
TEST(BulletTest, StepAndReadBackAllocateNothing) {
  for (const char* variant : kVariants) {
    for (const char* name : {"paper", "spherical-damped"}) {
      const auto sim = build_or_fail(variant, scenario(name), 1e-3);
      ASSERT_TRUE(sim);
      sim->step();  // anything Bullet sets up lazily, on the first step
      const long before = testing::allocations();
      double sum = 0.0;
      for (int i = 0; i < 1000; ++i) {
        sim->step();
        // The ball joint's state (three coordinates) is held inline too.
        sum += sim->state().theta() + sim->time() + sim->spin();
        if (const auto drift = sim->constraint_drift()) sum += drift->pivot;
      }
      EXPECT_EQ(testing::allocations() - before, 0) << variant << " " << name;
      EXPECT_TRUE(std::isfinite(sum));
    }
  }
}

TEST(BulletTest, BadOptionsAreRejected) {
  const Scenario s = scenario("paper", {{"duration", "0.01"}});
  const EngineVariant rigid = find_variant("bullet:rigidbody");
  const EngineVariant multi = find_variant("bullet:multibody");
  for (const EngineOptions& options :
       {EngineOptions{{"iterations", "2.5"}}, EngineOptions{{"iterations", "0"}},
        EngineOptions{{"erp", "1.5"}}, EngineOptions{{"erp", "x"}}}) {
    RunSettings settings;
    settings.options = options;
    EXPECT_THROW(run(rigid, s, settings), InputError) << options.begin()->first;
  }
  // The multibody has no constraint solver at work: it takes no options.
  RunSettings settings;
  settings.options = {{"iterations", "10"}};
  EXPECT_THROW(run(multi, s, settings), InputError);
}

}  // namespace
}  // namespace modalbench

namespace modalbench {
namespace {

// Bullet's own count of its internal steps, one forward dynamics each: one
// per step. Its sequential-impulse solver records the iterations it used:
// btRigidBody's hinge and slider are its constraints, solved in one call per
// step that stops once its residual reaches the threshold (0 by default:
// when the impulses no longer change), so fewer than the 10 allowed on
// average, and exactly 1 when 1 is allowed; btMultiBody's joints are its
// coordinates, and its solver, called with nothing to solve, stops after one.
TEST(BulletTest, DynamicsEvaluationsAndSolverIterations) {
  constexpr int kSteps = 500;
  const Scenario s = scenario("paper");
  for (const char* variant : {"multibody", "rigidbody"}) {
    const auto sim = build_or_fail(variant, s, 1e-3);
    ASSERT_TRUE(sim);
    for (int i = 0; i < kSteps; ++i) sim->step();
    EXPECT_EQ(testing::statistic(*sim, "dynamics_evaluations"), kSteps) << variant;
    EXPECT_EQ(testing::statistic(*sim, "solver_calls"), kSteps) << variant;
    const double per_step = testing::statistic(*sim, "solver_iterations") / kSteps;
    if (std::string(variant) == "multibody") {
      EXPECT_EQ(per_step, 1.0);
    } else {
      EXPECT_GT(per_step, 1.0);
      EXPECT_LT(per_step, 10.0);
    }
  }
  BuildResult one = build("rigidbody", s, 1e-3, {{"iterations", "1"}});
  ASSERT_TRUE(one.simulation);
  for (int i = 0; i < kSteps; ++i) one.simulation->step();
  EXPECT_EQ(testing::statistic(*one.simulation, "solver_iterations"), kSteps);
}

}  // namespace
}  // namespace modalbench
