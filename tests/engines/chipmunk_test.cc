// Tests of Chipmunk's own traps: a step that moves the positions first (the
// forces belong in the velocity update), the joints' error bias per second,
// iterations that do not matter here, warm-started joints across set_state,
// Debian's debug build (its start-up banner on stdout, its assertions that
// abort the process on a non-finite body or a body without a moment), the
// defaults that change a result, and the scenario's gravity.
#include <chipmunk/chipmunk.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "bench/run/run.h"
#include "core/integrators.h"
#include "engines/registry.h"
#include "tests/engines/allocation_counter.h"
#include "tests/support.h"

namespace modalbench {
namespace {

using modalbench::testing::info_value;

Scenario scenario(const std::string& name, std::initializer_list<Override> overrides = {}) {
  return find_scenario(name, std::span<const Override>(overrides.begin(), overrides.size()));
}

BuildResult build(const std::string& variant, const Scenario& s, const EngineOptions& options = {},
                  double dt = 0.0) {
  const EngineVariant ev = find_variant("chipmunk:" + variant);
  BuildResult b = ev.engine->build(s, *ev.variant, dt > 0.0 ? dt : s.dt, options);
  EXPECT_TRUE(b.simulation) << b.refusal;
  return b;
}

RunResult run_with(const std::string& variant, const Scenario& s, const EngineOptions& options = {},
                   double dt = 0.0) {
  RunSettings settings;
  settings.dt = dt;
  settings.options = options;
  return run(find_variant("chipmunk:" + variant), s, settings);
}

// Trap (forces set before the step are explicit Euler here, README): one
// cpSpaceStep from a moving state, damped and forced, is one positions-first
// semi-implicit Euler step to the maximal coordinates' own O((thetadot
// dt)^2) = 2.5e-7 (the bob's velocity, along the tangent at the old
// position, projected by the pivot onto the new one: 1.25e-7 measured), and
// far (1.5e-5) from the velocities-first step (a force set before the
// step, from the old positions, is neither: the conformance suite's
// FirstOrderEnergyBehavesAsTheDeclaredScheme sees its energy grow).
TEST(ChipmunkTest, OneStepIsOnePositionsFirstSemiImplicitEulerStep) {
  const Scenario s = scenario(
      "paper", {{"c_theta", "0.1"}, {"c_x", "1"}, {"T0", "0.2"}, {"F0", "1"}, {"Omega", "4.5"}});
  for (const char* variant : {"step", "corrected"}) {
    BuildResult b = build(variant, s);
    const PlanarState start{0.1, 0.02, 0.5, -0.3};
    b.simulation->set_state(start);
    b.simulation->step();
    const PlanarState q = b.simulation->state();
    const PlanarState pf = semi_implicit_euler_positions_first_step(s.parameters, start, s.dt, 0.0);
    const PlanarState vf = semi_implicit_euler_step(s.parameters, start, s.dt, 0.0);
    EXPECT_LT(testing::max_difference(q, pf), 2.5e-7) << variant;
    EXPECT_GT(testing::max_difference(q, vf), 1e-5) << variant;
  }
}

// Trap (error bias per second, README): Chipmunk's error bias is the
// fraction of a joint's error left after one second, so the fraction
// corrected per step, 1 - bias^dt, falls with dt, and the bob's drift off
// its circle (each step moves it along its tangent by L (thetadot dt)^2 / 2)
// is first order in dt: 3.9e-6 m at dt 1e-3 and 3.9e-7 at 1e-4 on `paper`.
// Corrected in full every step (error_bias 0) it is second order, as ODE's
// ERP correction is: 3.3e-8 m and 3.3e-10.
TEST(ChipmunkTest, DefaultErrorBiasLeavesADriftOfFirstOrderInDt) {
  const Scenario s = scenario("paper", {{"duration", "5"}});
  const auto drift = [&](const std::string& variant, double dt) {
    const RunResult r = run_with(variant, s, {}, dt);
    EXPECT_TRUE(r.constraint_drift.has_value());
    EXPECT_EQ(r.constraint_drift->rail, 0.0) << "the groove holds the cart on its rail exactly";
    return r.constraint_drift->pivot;
  };
  const double step_coarse = drift("step", 1e-3);
  const double step_fine = drift("step", 1e-4);
  const double corrected_coarse = drift("corrected", 1e-3);
  const double corrected_fine = drift("corrected", 1e-4);
  RecordProperty("step_drift_1e-3", fmt::format("{:.3e}", step_coarse));
  RecordProperty("step_drift_1e-4", fmt::format("{:.3e}", step_fine));
  RecordProperty("corrected_drift_1e-3", fmt::format("{:.3e}", corrected_coarse));
  RecordProperty("corrected_drift_1e-4", fmt::format("{:.3e}", corrected_fine));
  EXPECT_NEAR(std::log10(step_coarse / step_fine), 1.0, 0.1);
  EXPECT_NEAR(std::log10(corrected_coarse / corrected_fine), 2.0, 0.1);
  EXPECT_GT(step_coarse, 100 * corrected_coarse);
}

// The iterations do not matter here: the pivot and the groove act on
// different bodies, each solved exactly by one iteration (a 2 x 2 solve), so
// 1, 10 (the default) and 100 iterations agree to round-off over 10 s of
// `large-amplitude`; the option still reaches the space.
TEST(ChipmunkTest, IterationsConvergeAtOneHere) {
  const Scenario s = scenario("large-amplitude");
  const RunResult one = run_with("step", s, {{"iterations", "1"}});
  const RunResult ten = run_with("step", s);
  const RunResult hundred = run_with("step", s, {{"iterations", "100"}});
  EXPECT_EQ(info_value(one.engine_info, "iterations"), "1");
  EXPECT_EQ(info_value(ten.engine_info, "iterations"), "10");
  EXPECT_EQ(info_value(hundred.engine_info, "iterations"), "100");
  double worst = 0.0;
  for (std::size_t k = 0; k < ten.trajectory.q.size(); ++k) {
    worst = std::max({worst, std::abs(one.trajectory.q[k].theta() - ten.trajectory.q[k].theta()),
                      std::abs(hundred.trajectory.q[k].theta() - ten.trajectory.q[k].theta())});
  }
  RecordProperty("max_theta_difference", fmt::format("{:.3e}", worst));
  EXPECT_LT(worst, 1e-12);
}

// What changes a result is Chipmunk's own default, read from it, and
// recorded: 10 iterations, error bias (1 - 0.1f)^60 (0 for `corrected`), max bias
// infinite, space damping 1 (Trap (space damping is a fraction kept,
// README): off), sleeping off (Trap (sleeping, README)), double precision.
TEST(ChipmunkTest, SettingsDefaultToChipmunksAndAreRecorded) {
  const Scenario s = scenario("paper");
  const BuildResult step = build("step", s);
  const BuildResult corrected = build("corrected", s);
  EXPECT_EQ(info_value(step.info, "engine_version"), "7.0.3");
  EXPECT_EQ(info_value(step.info, "precision").rfind("double", 0), 0u);
  EXPECT_EQ(info_value(step.info, "iterations"), "10");
  // Chipmunk's default is cpfpow(1.0f - 0.1f, 60.0f): 0.9 rounded to float
  // first, 0.0017970074 rather than 0.9^60 = 0.0017970103.
  EXPECT_EQ(info_value(step.info, "error_bias"),
            fmt::format("{}", std::pow(static_cast<double>(1.0f - 0.1f), 60.0)));
  EXPECT_EQ(info_value(corrected.info, "error_bias"), "0");
  EXPECT_EQ(info_value(step.info, "max_bias"), "inf");
  EXPECT_EQ(info_value(step.info, "damping").rfind("1 ", 0), 0u);
  EXPECT_EQ(info_value(step.info, "sleep_time_threshold").rfind("inf ", 0), 0u);
  const BuildResult set = build("step", s, {{"error_bias", "0.5"}});
  EXPECT_EQ(info_value(set.info, "error_bias"), "0.5");
}

// Trap (debug banner on stdout, README): the first cpSpaceNew of the
// process printed two lines on stdout; the adapter made that space at
// start-up with stdout captured, so that building and stepping print
// nothing, and records that the library is a debug build.
TEST(ChipmunkTest, BuildingPrintsNothing) {
  const Scenario s = scenario("paper", {{"duration", "0.1"}});
  std::string info_build;
  const std::string printed = capture_output([&] {
    const BuildResult b = build("step", s);
    for (int i = 0; i < 10; ++i) b.simulation->step();
    info_build = info_value(b.info, "build");
  });
  EXPECT_EQ(printed, "");
  EXPECT_EQ(info_build.rfind("debug", 0), 0u) << info_build;
}

// Trap (zero inertia, docs/engine-traps.md): Chipmunk itself aborts the
// process on a body without a moment once it steps it; the adapter refuses
// the point-mass bob before calling Chipmunk.
TEST(ChipmunkTest, ZeroMomentAbortsChipmunkSoTheAdapterRefusesIt) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        cpSpace* space = cpSpaceNew();
        cpBody* body = cpSpaceAddBody(space, cpBodyNew(1.0, 0.0));
        cpSpaceStep(space, 1e-3);
        cpBodyFree(body);
        cpSpaceFree(space);
      },
      "moment must be positive");
  const EngineVariant ev = find_variant("chipmunk:step");
  const Scenario s = scenario("paper-point-mass");
  const BuildResult b = ev.engine->build(s, *ev.variant, s.dt, {});
  EXPECT_FALSE(b.simulation);
  EXPECT_NE(b.refusal.find("bob_radius"), std::string::npos) << b.refusal;
}

// Trap (diverging bodies abort the process, README): Chipmunk aborts on a
// body whose velocity is not finite; the adapter never gives it one. A state
// not finite or beyond 1e100 is not stepped and reads back NaN, which the
// harness reports as divergence; a blow-up (`stiff` at dt 0.2, omega_2 dt =
// 9.6) ends as diverged, not as a crash.
TEST(ChipmunkTest, NonFiniteBodiesAreStoppedNotAborted) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        cpBody* body = cpBodyNew(1.0, 1.0);
        cpBodySetVelocity(body, cpv(std::numeric_limits<double>::quiet_NaN(), 0.0));
        cpBodyFree(body);
      },
      "velocity is invalid");
  const Scenario s = scenario("paper");
  BuildResult b = build("step", s);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const PlanarState& bad :
       {PlanarState{nan, 0.0, 0.0, 0.0}, PlanarState{0.1, 0.0, 1e200, 0.0},
        PlanarState{0.1, std::numeric_limits<double>::infinity(), 0.0, 0.0}}) {
    b.simulation->set_state(bad);
    b.simulation->step();
    EXPECT_TRUE(std::isnan(b.simulation->state().theta()));
  }
  // And back to a state it can step.
  b.simulation->set_state(s.initial_state());
  b.simulation->step();
  EXPECT_TRUE(std::isfinite(b.simulation->state().theta()));
  const RunResult r = run_with("step", scenario("stiff"), {}, 0.2);
  EXPECT_TRUE(r.diverged);
}

// Trap (default gravity, docs/engine-traps.md): Chipmunk's gravity
// defaults to 0; the scenario's is set. On the Moon (g = 1.62) the run
// follows core's positions-first step within the variant's tolerance.
TEST(ChipmunkTest, GravityIsTheScenarios) {
  const Scenario s = scenario("paper", {{"g", "1.62"}});
  BuildResult b = build("corrected", s);
  const double worst =
      testing::max_theta_difference(*b.simulation, s, semi_implicit_euler_positions_first_step);
  const EngineVariant ev = find_variant("chipmunk:corrected");
  EXPECT_LE(worst, ev.variant->checks.scheme_tolerance);
}

// Trap (sleeping, README): from rest at equilibrium (`forced`), the bodies
// do not sleep: the forcing moves them as core's step does.
TEST(ChipmunkTest, BodiesAtRestDoNotSleep) {
  const Scenario s = scenario("forced", {{"duration", "5"}});
  BuildResult b = build("corrected", s);
  const double worst =
      testing::max_theta_difference(*b.simulation, s, semi_implicit_euler_positions_first_step);
  EXPECT_LE(worst, find_variant("chipmunk:corrected").variant->checks.scheme_tolerance);
  EXPECT_GT(std::abs(b.simulation->state().x()), 1e-3);
}

// Trap (time, docs/engine-traps.md), and a step that allocates nothing
// of the adapter's (Chipmunk is C: any operator new would be the adapter's).
TEST(ChipmunkTest, TimeIsStepsTimesDtAndStepsAllocateNothing) {
  const Scenario s = scenario("forced");
  BuildResult b = build("step", s, {}, 1e-4);
  b.simulation->step();
  const long before = testing::allocations();
  for (int i = 0; i < 99'999; ++i) b.simulation->step();
  EXPECT_EQ(testing::allocations(), before);
  EXPECT_EQ(b.simulation->time(), 100'000 * 1e-4);
  EXPECT_EQ(testing::statistic(*b.simulation, "dynamics_evaluations"), 100'000.0);
}

// The engine's first variant, for its engine and its list of variants.
EngineVariant all_of(std::string_view engine) {
  for (const EngineVariant& ev : all_variants()) {
    if (ev.engine->name == engine) return ev;
  }
  ADD_FAILURE() << engine << " is not registered";
  return {};
}

// The spherical system (README, "Ball joint"): a 2D engine has no ball
// joint and no out-of-plane motion; every variant refuses it in one line
// that says so.
TEST(ChipmunkTest, RefusesTheBallJointAsA2dEngine) {
  Scenario s = find_scenario("paper");
  s.parameters.joint = Joint::kBall;
  s.initial.phi0_deg = 3.0;
  const EngineVariant any = all_of("chipmunk");
  ASSERT_TRUE(any.engine);
  for (const Variant& v : any.engine->variants) {
    const BuildResult b = any.engine->build(s, v, s.dt, {});
    EXPECT_FALSE(b.simulation) << v.name;
    EXPECT_NE(b.refusal.find("Chipmunk is a 2D engine"), std::string::npos) << b.refusal;
    EXPECT_NE(b.refusal.find("ball joint"), std::string::npos) << b.refusal;
    EXPECT_EQ(b.refusal.find('\n'), std::string::npos) << b.refusal;
    EXPECT_THROW(run(EngineVariant{any.engine, &v}, s, {}), RefusedError);
  }
}

}  // namespace
}  // namespace modalbench
