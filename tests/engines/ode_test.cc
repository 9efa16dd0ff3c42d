// Tests where ODE differs from the other engines: maximal coordinates (the
// joints drift, and the drift is reported), forces consumed at every step,
// QuickStep's global random generator and its unconverged default, the run
// options, and the zero-inertia bob that would abort the process.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <numbers>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <ode/ode.h>

#include "bench/run/run.h"
#include "core/integrators.h"
#include "engines/registry.h"
#include "tests/engines/allocation_counter.h"
#include "tests/engines/ball_joint_support.h"
#include "tests/support.h"

namespace modalbench {
namespace {

using modalbench::testing::info_value;

BuildResult build(const std::string& variant, const Scenario& s, const EngineOptions& options = {},
                  double dt = 0.0) {
  const EngineVariant ev = find_variant("ode:" + variant);
  BuildResult b = ev.engine->build(s, *ev.variant, dt > 0.0 ? dt : s.dt, options);
  EXPECT_TRUE(b.simulation) << b.refusal;
  return b;
}

RunResult run_with(const std::string& variant, const Scenario& s, const EngineOptions& options,
                   double dt = 0.0) {
  RunSettings settings;
  settings.dt = dt;
  settings.options = options;
  return run(find_variant("ode:" + variant), s, settings);
}

Scenario short_paper(const char* duration) {
  const Override o[] = {{"duration", duration}};
  return find_scenario("paper", o);
}

// The ball joint (README, "Ball joint"): a dBallJoint at the pivot. Its
// state reads back out of the x-z plane, with no spin, in both variants.
TEST(OdeBallJoint, StateReadsBackOutOfThePlane) {
  const Scenario s = testing::spherical_scenario();
  for (const char* variant : {"step", "quickstep"}) {
    const BuildResult b = build(variant, s);
    ASSERT_TRUE(b.simulation);
    EXPECT_EQ(info_value(b.info, "joint"), "dBallJoint at the pivot");
    Simulation& sim = *b.simulation;
    const State start = s.initial_state();
    ASSERT_EQ(sim.state().dof(), 3u);
    for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(sim.state()[i], start[i], 1e-15) << i;
    const State pose{-0.4, 0.25, -0.03, 0.9, -0.6, 0.1};
    sim.set_state(pose);
    for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(sim.state()[i], pose[i], 1e-14) << i;
    EXPECT_LT(std::abs(sim.spin()), 1e-15);
  }
}

// On a planar start (phi0 = phidot0 = 0) the ball joint is the hinge:
// dWorldStep gives the same numbers bit for bit (the ball's three rows are
// the hinge's three point rows, and its two axis rows carry no load in the
// plane), and phi stays exactly 0. QuickStep's SOR, stopped at 20
// iterations over a different set of rows, ends elsewhere: measured 1.5e-4
// rad in theta, 4.5e-5 m in x over 10 s (README, "Ball joint").
TEST(OdeBallJoint, OnAPlanarStartTheBallIsTheHinge) {
  const Scenario flat = testing::spherical_scenario(5.0, 0.0);
  const testing::BallAgainstHinge step = testing::ball_against_hinge("ode:step", flat);
  EXPECT_EQ(step.theta, 0.0);
  EXPECT_EQ(step.x, 0.0);
  EXPECT_EQ(step.phi, 0.0);
  const testing::BallAgainstHinge quick = testing::ball_against_hinge("ode:quickstep", flat);
  EXPECT_EQ(quick.phi, 0.0);
  EXPECT_GT(quick.theta, 1e-5);
  EXPECT_LT(quick.theta, 3e-4);
  // With damping: the ball's torque -c_theta omega is the hinge's joint
  // torque, bit for bit again in dWorldStep.
  Scenario damped = testing::spherical_from("damped", 0.0);
  damped.duration = 5.0;
  const testing::BallAgainstHinge d = testing::ball_against_hinge("ode:step", damped);
  EXPECT_EQ(d.theta, 0.0);
  EXPECT_EQ(d.x, 0.0);
}

// dWorldStep's error against the fine reference falls as dt (first order):
// measured over 2 s of `spherical`, 3.785e-4, 1.892e-4, 9.456e-5 rad in theta
// at dt 2e-3, 1e-3, 5e-4 (phi 2.61e-4, 1.30e-4, 6.50e-5).
TEST(OdeBallJoint, StepErrorFallsAtFirstOrder) {
  const Scenario s = testing::spherical_scenario(5.0, 3.0, 0.02, 2.0);
  for (std::size_t i : {spherical::kTheta, spherical::kPhi}) {
    const double coarse = testing::max_error("ode:step", s, 2e-3, i);
    const double mid = testing::max_error("ode:step", s, 1e-3, i);
    const double fine = testing::max_error("ode:step", s, 5e-4, i);
    EXPECT_NEAR(coarse / mid, 2.0, 0.05) << i;
    EXPECT_NEAR(mid / fine, 2.0, 0.05) << i;
  }
}

// dWorldStep does not take core's general::semi_implicit_euler_step on the
// spherical system: it turns the bob by the rotation exp(dt omega') (ODE's
// body rotation update), not theta and phi by dt times their new rates, and
// the two first-order schemes differ by O(dt): 6.85e-6 rad in theta over 10 s
// of `spherical` at dt 1e-3, 3.39e-6 at 5e-4 (2.9e-3 on spherical-large). It
// takes the rotation-group semi-implicit Euler (ball_joint_support.h's
// rotation_semi_implicit_euler_step) but for the bob's centre moving along
// its tangent and pulled back by the ERP, as on the hinge: 4.46e-7 at dt
// 1e-3, 1.11e-7 at 5e-4 (falling as dt^2).
TEST(OdeBallJoint, StepTakesTheRotationSemiImplicitEulerNotCores) {
  const Scenario s = testing::spherical_scenario();
  double to_rotation[2];
  double to_core[2];
  int k = 0;
  for (double dt : {1e-3, 5e-4}) {
    const testing::BallRun r = testing::run_variant("ode:step", s, dt);
    to_rotation[k] =
        testing::max_difference(r.states, testing::rotation_semi_implicit_euler(s, dt), 0);
    to_core[k] = testing::max_difference(r.states, testing::core_semi_implicit_euler(s, dt), 0);
    ++k;
  }
  EXPECT_LT(to_rotation[0], 6e-7);
  EXPECT_NEAR(to_rotation[0] / to_rotation[1], 4.0, 0.2);
  EXPECT_GT(to_core[0], 5e-6);
  EXPECT_NEAR(to_core[0] / to_core[1], 2.0, 0.1);
  // The damping (-c_theta omega) and the forcing (F0 on the cart) are the
  // same scheme's: measured 1.2e-7 and 5.3e-8 rad from it.
  for (const char* planar : {"damped", "forced"}) {
    const Scenario d = testing::spherical_from(planar);
    const testing::BallRun r = testing::run_variant("ode:step", d, 1e-3);
    EXPECT_LT(testing::max_difference(r.states, testing::rotation_semi_implicit_euler(d, 1e-3), 0),
              2e-7)
        << planar;
  }
}

// The spin about the rod starts at 0 and the system conserves it: dWorldStep
// keeps it to 3.9e-12 rad/s over 10 s of `spherical` (6.6e-9 on
// spherical-large); QuickStep, unconverged, lets it reach 2.0e-4 (1.6e-2),
// the bob turning about its own centre out of step with its swing, as on the
// hinge (QuickStepReportsItsUnconvergedHinge).
TEST(OdeBallJoint, SpinStaysZero) {
  const Scenario s = testing::spherical_scenario();
  const Scenario large = testing::spherical_scenario(30.0, 20.0);
  EXPECT_LT(testing::run_variant("ode:step", s, 1e-3).max_abs_spin, 1e-11);
  EXPECT_LT(testing::run_variant("ode:step", large, 1e-3).max_abs_spin, 2e-8);
  const double quick = testing::run_variant("ode:quickstep", s, 1e-3).max_abs_spin;
  EXPECT_GT(quick, 1e-5);
  EXPECT_LT(quick, 1e-3);
}

// The joints drift only as far as the ERP lets them: over 10 s of
// `spherical` at dt 1e-3 the bob is at most 2.14e-7 m beyond L (9.6e-6 on
// spherical-large), the cart 2.9e-11 m off its rail.
TEST(OdeBallJoint, StepReportsSmallConstraintDrift) {
  const testing::BallRun r = testing::run_variant("ode:step", testing::spherical_scenario(), 1e-3);
  EXPECT_GT(r.max_pivot_drift, 1e-8);
  EXPECT_LT(r.max_pivot_drift, 3e-7);
  EXPECT_LT(r.max_rail_drift, 1e-10);
}

// The out-of-plane mode on a phi-only start (theta0 = x0 = 0, phi0 3 deg):
// dWorldStep's frequency is the fine reference's to 9.2e-7 (the scheme's
// (omega dt)^2 / 24 = 1.0e-6); the reference's is omega_phi less the
// amplitude's phi0^2 / 16 = 1.71e-4 (the nonlinear pendulum's). QuickStep's
// is 3.1e-4 low.
TEST(OdeBallJoint, OutOfPlaneFrequencyIsOmegaPhi) {
  const Scenario s = testing::spherical_scenario(0.0, 3.0, 0.0);
  const double reference = testing::crossing_frequency(testing::fine_reference(s, 1e-3), 1, 1e-3);
  const double omega = testing::omega_phi(s.parameters);
  const double phi0 = 3.0 * std::numbers::pi / 180.0;
  EXPECT_NEAR(1.0 - reference / omega, phi0 * phi0 / 16.0, 1e-5);
  const double step =
      testing::crossing_frequency(testing::run_variant("ode:step", s, 1e-3).states, 1, 1e-3);
  EXPECT_LT(std::abs(step / reference - 1.0), 1.5e-6);
  const double quick =
      testing::crossing_frequency(testing::run_variant("ode:quickstep", s, 1e-3).states, 1, 1e-3);
  EXPECT_LT(std::abs(quick / reference - 1.0), 1e-3);
}

// T0 is refused for the ball joint, with the reason, before ODE is called.
TEST(OdeBallJoint, RefusesTheTorqueT0) {
  Scenario s = testing::spherical_from("forced");
  s.parameters.T0 = 0.5;
  for (const char* variant : {"step", "quickstep"}) {
    const EngineVariant ev = find_variant(std::string("ode:") + variant);
    const BuildResult b = ev.engine->build(s, *ev.variant, s.dt, {});
    EXPECT_FALSE(b.simulation);
    EXPECT_NE(b.refusal.find("T0"), std::string::npos) << b.refusal;
    EXPECT_NE(b.refusal.find("spin"), std::string::npos) << b.refusal;
    EXPECT_EQ(b.refusal.find('\n'), std::string::npos) << b.refusal;
  }
}

// QuickStep shuffles its rows with ODE's global generator: with the seed
// fixed per run, a rerun is bit-identical; another seed gives another result.
TEST(OdeTest, QuickStepIsBitIdenticalForItsSeedAndDependsOnIt) {
  const Scenario s = short_paper("2");
  const RunResult a = run_with("quickstep", s, {});
  const RunResult b = run_with("quickstep", s, {});
  const RunResult c = run_with("quickstep", s, {{"seed", "12345"}});
  EXPECT_EQ(a.trajectory.q, b.trajectory.q);
  EXPECT_NE(a.trajectory.q.back(), c.trajectory.q.back());
  // The seed is a setting of the run: recorded in the info.
  EXPECT_EQ(info_value(a.engine_info, "seed"), "0");
  EXPECT_EQ(info_value(c.engine_info, "seed"), "12345");
}

// set_state restarts the generator: the same simulation, reset, repeats
// itself exactly (the generator's state is not left where the last run ended).
TEST(OdeTest, QuickStepSetStateRestartsItsGenerator) {
  const Scenario s = short_paper("1");
  const BuildResult b = build("quickstep", s);
  ASSERT_TRUE(b.simulation);
  Simulation& sim = *b.simulation;
  for (int i = 0; i < 500; ++i) sim.step();
  const State first = sim.state();
  sim.set_state(s.initial_state());
  for (int i = 0; i < 500; ++i) sim.step();
  EXPECT_EQ(sim.state(), first);
}

// dWorldStep holds the joints to what its ERP correction allows. Measured
// over 10 s of `paper` at dt 1e-3: the bob at most 1.7e-7 m beyond L from the
// pivot, the cart 2.9e-11 m off its rail.
TEST(OdeTest, StepReportsSmallConstraintDrift) {
  const RunResult r = run_with("step", find_scenario("paper"), {});
  ASSERT_TRUE(r.constraint_drift);
  EXPECT_GT(r.constraint_drift->pivot, 0.0);
  EXPECT_LT(r.constraint_drift->pivot, 5e-7);
  EXPECT_LT(r.constraint_drift->rail, 1e-9);
}

// Trap (QuickStep unconverged, engines/ode/README.md): QuickStep at its default
// 20 iterations does not converge this hinge. That is a finding, reported, not
// hidden: the pivot drifts 2.3e-5 m over 10 s of `paper` at dt 1e-3 (a hundred
// times dWorldStep's), and the bob's spin parts from its orbit (up to
// 0.22 rad/s; 1.9e-8 rad/s in dWorldStep); with 1000 iterations both fall to
// dWorldStep's.
TEST(OdeTest, QuickStepReportsItsUnconvergedHinge) {
  const Scenario s = find_scenario("paper");
  const RunResult twenty = run_with("quickstep", s, {});
  const RunResult many = run_with("quickstep", s, {{"iterations", "1000"}});
  const RunResult step = run_with("step", s, {});
  ASSERT_TRUE(twenty.constraint_drift && many.constraint_drift && step.constraint_drift);
  EXPECT_GT(twenty.constraint_drift->pivot, 1e-6);
  EXPECT_LT(many.constraint_drift->pivot, 2 * step.constraint_drift->pivot);
  ASSERT_EQ(twenty.engine_statistics.size(), 2u);  // and dynamics_evaluations
  EXPECT_EQ(twenty.engine_statistics[0].first, "thetadot_spin_mismatch_max_abs");
  EXPECT_GT(twenty.engine_statistics[0].second, 1e-2);
  EXPECT_LT(many.engine_statistics[0].second, 1e-6);
}

// QuickStep converged is dWorldStep: with 1000 iterations the two agree to
// 1.4e-14 rad over 10 s of `paper` at dt 1e-3 (measured), where at the
// default 20 they differ by 1.7e-3 rad.
TEST(OdeTest, QuickStepConvergesToStep) {
  const Scenario s = find_scenario("paper");
  const RunResult step = run_with("step", s, {});
  const RunResult many = run_with("quickstep", s, {{"iterations", "1000"}});
  const RunResult twenty = run_with("quickstep", s, {});
  double converged = 0.0;
  double unconverged = 0.0;
  for (std::size_t k = 0; k < step.trajectory.q.size(); ++k) {
    converged =
        std::max(converged, std::abs(many.trajectory.q[k].theta() - step.trajectory.q[k].theta()));
    unconverged = std::max(unconverged,
                           std::abs(twenty.trajectory.q[k].theta() - step.trajectory.q[k].theta()));
  }
  EXPECT_LT(converged, 1e-12);
  EXPECT_GT(unconverged, 1e-4);
}

// ODE consumes and zeroes the forces at every step; the adapter adds the
// spring afresh each time. Accumulated forces would grow step by step and
// leave core's semi-implicit Euler at once; computed from the wrong state
// they would differ at first order. Measured: 3.9e-9 rad over 10 s of
// `paper` at dt 1e-4 (ERP's drift, scaling as dt^2), 8.0e-6 rad on
// large-amplitude.
TEST(OdeTest, StepFollowsSemiImplicitEulerSoForcesAreNotAccumulated) {
  for (const char* name : {"paper", "large-amplitude"}) {
    Scenario s = find_scenario(name);
    s.dt = 1e-4;
    const BuildResult b = build("step", s);
    ASSERT_TRUE(b.simulation);
    const double worst = testing::max_theta_difference(*b.simulation, s, semi_implicit_euler_step);
    EXPECT_LT(worst, std::string(name) == "paper" ? 1e-8 : 2e-5) << name;
  }
}

// Damping and forcing (README, Damping and forcing). QuickStep is not
// declared the semi-implicit Euler scheme at its default 20 iterations, so
// the conformance suite does not test its damping: with its iterations
// converged (1000) it is dWorldStep, and treats the damping explicitly, the
// torque and force of the step's start. Measured over 20 s of `damped` at
// dt 1e-3: 9.7e-8 rad from core's explicit-damping step (dWorldStep's ERP
// difference), 1.5e-4 from the implicit one. At its default 20 iterations
// it is neither: 3.7e-4 rad from the explicit step and 2.7e-4 from the
// implicit one, the unconverged hinge's own error (1.7e-3 on `paper`, where
// nothing damps it).
TEST(OdeTest, QuickStepConvergedTreatsDampingExplicitly) {
  const Scenario s = find_scenario("damped");
  const BuildResult b = build("quickstep", s, {{"iterations", "1000"}});
  ASSERT_TRUE(b.simulation);
  const testing::ThetaDifferences d = testing::max_theta_differences(
      *b.simulation, s, semi_implicit_euler_step, semi_implicit_euler_implicit_damping_step);
  RecordProperty("explicit", fmt::format("{:.3e}", d.first));
  RecordProperty("implicit", fmt::format("{:.3e}", d.second));
  EXPECT_LT(d.first, 1e-6);
  EXPECT_GT(d.second, 1e-5);
  const BuildResult twenty = build("quickstep", s);
  ASSERT_TRUE(twenty.simulation);
  const testing::ThetaDifferences u = testing::max_theta_differences(
      *twenty.simulation, s, semi_implicit_euler_step, semi_implicit_euler_implicit_damping_step);
  RecordProperty("explicit_20_iterations", fmt::format("{:.3e}", u.first));
  RecordProperty("implicit_20_iterations", fmt::format("{:.3e}", u.second));
  EXPECT_GT(u.first, 1e-4);  // unconverged: neither scheme
}

// The forcing's time is the step count times dt in engine_steps too,
// carrying on from the steps taken with step(): 1000 steps, then 1000 more of
// engine_steps, end where 2000 steps end, bit for bit, on `forced`.
TEST(OdeTest, EngineStepsCarryTheForcingsClockOn) {
  const Scenario s = find_scenario("forced");
  const BuildResult a = build("step", s);
  const BuildResult e = build("step", s);
  ASSERT_TRUE(a.simulation && e.simulation);
  for (int i = 0; i < 2000; ++i) a.simulation->step();
  for (int i = 0; i < 1000; ++i) e.simulation->step();
  e.simulation->engine_steps(1000);
  EXPECT_EQ(e.simulation->state(), a.simulation->state());
  EXPECT_GT(std::abs(a.simulation->state().x()), 1e-3);
}

// The info says how damping and forcing are applied, and only when there is
// some: an undamped, unforced run's info is what it always was.
TEST(OdeTest, InfoSaysHowDampingAndForcingAreApplied) {
  EXPECT_EQ(info_value(build("step", find_scenario("paper")).info, "joint_damping_and_forcing"),
            "<missing>");
  for (const char* name : {"damped", "forced"}) {
    EXPECT_NE(info_value(build("step", find_scenario(name)).info, "joint_damping_and_forcing")
                  .find("dJointAddHingeTorque"),
              std::string::npos)
        << name;
  }
}

// ODE keeps no time: the adapter counts steps and multiplies, so the clock
// carries no accumulated round-off.
TEST(OdeTest, TimeIsStepsTimesDt) {
  const Scenario s = find_scenario("paper");
  const BuildResult b = build("step", s, {}, 1e-4);
  ASSERT_TRUE(b.simulation);
  for (int i = 0; i < 10000; ++i) b.simulation->step();
  EXPECT_EQ(b.simulation->time(), 10000 * 1e-4);
  b.simulation->set_state(s.initial_state());
  EXPECT_EQ(b.simulation->time(), 0.0);
}

// ERP, CFM and the iteration count are ODE's world defaults unless set, and
// the info reports what the world holds.
TEST(OdeTest, SettingsDefaultToOdesAndAreRecorded) {
  const Scenario s = short_paper("0.01");
  const BuildResult step = build("step", s);
  EXPECT_EQ(info_value(step.info, "erp"), "0.2");
  EXPECT_EQ(info_value(step.info, "cfm"), "1e-10");
  EXPECT_EQ(info_value(step.info, "iterations"), "<missing>");
  EXPECT_EQ(info_value(step.info, "engine_version"), dODE_VERSION);
  EXPECT_EQ(info_value(step.info, "precision").rfind("double", 0), 0u);
  const BuildResult quick =
      build("quickstep", s, {{"erp", "0.5"}, {"cfm", "1e-6"}, {"iterations", "50"}});
  EXPECT_EQ(info_value(quick.info, "erp"), "0.5");
  EXPECT_EQ(info_value(quick.info, "cfm"), "1e-06");
  EXPECT_EQ(info_value(quick.info, "iterations"), "50");
  EXPECT_EQ(info_value(build("quickstep", s).info, "iterations"), "20");
}

// The options reach the solver: each changes the trajectory.
TEST(OdeTest, OptionsChangeTheResult) {
  const Scenario s = short_paper("2");
  const State step = run_with("step", s, {}).trajectory.q.back();
  EXPECT_NE(run_with("step", s, {{"erp", "0.5"}}).trajectory.q.back(), step);
  EXPECT_NE(run_with("step", s, {{"cfm", "1e-4"}}).trajectory.q.back(), step);
  const State quick = run_with("quickstep", s, {}).trajectory.q.back();
  EXPECT_NE(run_with("quickstep", s, {{"iterations", "50"}}).trajectory.q.back(), quick);
  EXPECT_NE(run_with("quickstep", s, {{"erp", "0.5"}}).trajectory.q.back(), quick);
}

TEST(OdeTest, BadOptionsAreInputErrors) {
  const Scenario s = short_paper("0.01");
  for (const EngineOptions& o :
       {EngineOptions{{"erp", "1.5"}}, EngineOptions{{"erp", "-0.1"}},
        EngineOptions{{"erp", "high"}}, EngineOptions{{"cfm", "-1e-9"}},
        EngineOptions{{"iterations", "2.5"}}, EngineOptions{{"iterations", "0"}},
        EngineOptions{{"seed", "-1"}}, EngineOptions{{"seed", "0.5"}}}) {
    EXPECT_THROW(run_with("quickstep", s, o), InputError)
        << o.begin()->first << "=" << o.begin()->second;
  }
  // dWorldStep has no iterations and no generator: those options are errors there.
  EXPECT_THROW(run_with("step", s, {{"iterations", "50"}}), InputError);
  EXPECT_THROW(run_with("step", s, {{"seed", "1"}}), InputError);
}

// ODE aborts the whole process on a body without rotational inertia ("inertia
// must be positive definite"): the adapter refuses before calling it, naming
// bob_radius. Reaching the expectations at all shows ODE was not called.
TEST(OdeTest, RefusesTheZeroInertiaBobBeforeCallingOde) {
  const Scenario s = find_scenario("paper-point-mass");
  for (const char* variant : {"step", "quickstep"}) {
    const EngineVariant ev = find_variant(std::string("ode:") + variant);
    const BuildResult b = ev.engine->build(s, *ev.variant, s.dt, {});
    EXPECT_FALSE(b.simulation);
    EXPECT_NE(b.refusal.find("bob_radius"), std::string::npos) << b.refusal;
    EXPECT_NE(b.refusal.find("inertia must be positive definite"), std::string::npos) << b.refusal;
    EXPECT_THROW(run(ev, s, {}), RefusedError);
  }
}

// ODE's own allocations, counted through its allocation hooks, and the C++
// ones (operator new, the adapter's): after the first step has sized the
// world's step memory, stepping allocates nothing.
std::int64_t g_ode_allocations = 0;
void* counting_alloc(dsizeint size) {
  ++g_ode_allocations;
  return std::malloc(size);
}
void* counting_realloc(void* p, dsizeint, dsizeint size) {
  ++g_ode_allocations;
  return std::realloc(p, size);
}

TEST(OdeTest, StepsAllocateNothingInOde) {
  // The hooks see ODE's allocations: building a world makes some.
  dSetAllocHandler(&counting_alloc);
  dSetReallocHandler(&counting_realloc);
  g_ode_allocations = 0;
  EXPECT_TRUE(build("step", find_scenario("paper")).simulation);
  EXPECT_GT(g_ode_allocations, 0);
  dSetAllocHandler(nullptr);
  dSetReallocHandler(nullptr);
  for (const char* variant : {"step", "quickstep"}) {
    for (const char* name : {"paper", "spherical-damped"}) {
      const BuildResult b = build(variant, find_scenario(name));
      ASSERT_TRUE(b.simulation);
      b.simulation->step();
      dSetAllocHandler(&counting_alloc);
      dSetReallocHandler(&counting_realloc);
      g_ode_allocations = 0;
      const long before = testing::allocations();
      double sum = 0.0;
      for (int i = 0; i < 1000; ++i) {
        b.simulation->step();
        // The ball joint's state (three coordinates) is held inline too.
        sum += b.simulation->state().theta() + b.simulation->time() + b.simulation->spin();
      }
      dSetAllocHandler(nullptr);
      dSetReallocHandler(nullptr);
      EXPECT_EQ(g_ode_allocations, 0) << variant << " " << name;
      EXPECT_EQ(testing::allocations() - before, 0) << variant << " " << name;
      EXPECT_TRUE(std::isfinite(sum));
    }
  }
}

}  // namespace
}  // namespace modalbench

namespace modalbench {
namespace {

// ODE counts nothing: each step is one call of its stepper, one solve of
// the constrained dynamics, which the adapter counts from set_state(). What
// QuickStep iterates is its setting, recorded in the info.
TEST(OdeTest, DynamicsEvaluationsAreOneStepperCallPerStep) {
  for (const char* variant : {"step", "quickstep"}) {
    BuildResult b = build(variant, find_scenario("damped"));
    ASSERT_TRUE(b.simulation);
    for (int i = 0; i < 300; ++i) b.simulation->step();
    EXPECT_EQ(testing::statistic(*b.simulation, "dynamics_evaluations"), 300.0) << variant;
    b.simulation->set_state(find_scenario("damped").initial_state());
    EXPECT_EQ(testing::statistic(*b.simulation, "dynamics_evaluations"), 0.0) << variant;
    EXPECT_NE(
        info_value(b.info, "dynamics_evaluations")
            .find(std::string(variant) == "step" ? "dWorldStep calls" : "dWorldQuickStep calls"),
        std::string::npos);
  }
}

}  // namespace
}  // namespace modalbench
