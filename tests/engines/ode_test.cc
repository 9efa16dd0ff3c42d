// Tests where ODE differs from the other engines: maximal coordinates (the
// joints drift, and the drift is reported), forces consumed at every step,
// QuickStep's global random generator and its unconverged default, the run
// options, and the zero-inertia bob that would abort the process.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <ode/ode.h>

#include "bench/run/run.h"
#include "core/integrators.h"
#include "engines/registry.h"
#include "tests/engines/allocation_counter.h"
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
    unconverged =
        std::max(unconverged, std::abs(twenty.trajectory.q[k].theta() - step.trajectory.q[k].theta()));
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
  const PlanarState step = run_with("step", s, {}).trajectory.q.back();
  EXPECT_NE(run_with("step", s, {{"erp", "0.5"}}).trajectory.q.back(), step);
  EXPECT_NE(run_with("step", s, {{"cfm", "1e-4"}}).trajectory.q.back(), step);
  const PlanarState quick = run_with("quickstep", s, {}).trajectory.q.back();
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
    const BuildResult b = build(variant, find_scenario("paper"));
    ASSERT_TRUE(b.simulation);
    b.simulation->step();
    dSetAllocHandler(&counting_alloc);
    dSetReallocHandler(&counting_realloc);
    g_ode_allocations = 0;
    const long before = testing::allocations();
    double sum = 0.0;
    for (int i = 0; i < 1000; ++i) {
      b.simulation->step();
      sum += b.simulation->state().theta() + b.simulation->time();
    }
    dSetAllocHandler(nullptr);
    dSetReallocHandler(nullptr);
    EXPECT_EQ(g_ode_allocations, 0) << variant;
    EXPECT_EQ(testing::allocations() - before, 0) << variant;
    EXPECT_TRUE(std::isfinite(sum));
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
