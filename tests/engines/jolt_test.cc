// The jolt external engine's own traps (engines/jolt/README.md, Traps):
// each test checks an analytic or core answer that the trap would break, or
// shows, through an engine option that puts Jolt's default back, what Jolt
// does without the driver's safeguard.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <span>
#include <string>

#include <gtest/gtest.h>

#include "core/integrators.h"
#include "core/model.h"
#include "engines/registry.h"
#include "tests/engines/precision.h"
#include "tests/support.h"

namespace modalbench {
namespace {

using modalbench::testing::info_value;

Scenario scenario(const std::string& name, std::initializer_list<Override> overrides = {}) {
  return find_scenario(name, std::span<const Override>(overrides.begin(), overrides.size()));
}

BuildResult build(const std::string& variant, const Scenario& s, double dt,
                  const EngineOptions& options = {}) {
  const EngineVariant ev = find_variant("jolt:" + variant);
  return ev.engine->build(s, *ev.variant, dt, options);
}

std::unique_ptr<Simulation> build_or_fail(const std::string& variant, const Scenario& s, double dt,
                                          const EngineOptions& options = {}) {
  BuildResult b = build(variant, s, dt, options);
  EXPECT_TRUE(b.simulation) << b.refusal;
  return std::move(b.simulation);
}

// The largest |theta| difference from core's semi-implicit Euler step
// (velocities first, damping explicit) over the scenario at dt.
double theta_difference_from_core(Simulation& sim, const Scenario& s, double dt) {
  PlanarState q = s.initial_state();
  double worst = 0.0;
  for (std::int64_t i = 0; i < s.steps(dt); ++i) {
    const double t = sim.time();
    sim.step();
    q = semi_implicit_euler_step(s.parameters, q, dt, t);
    worst = std::max(worst, std::abs(sim.state().theta() - q.theta));
  }
  return worst;
}

// The energy at the end of `paper` relative to its start.
double relative_energy_change(Simulation& sim, const Scenario& s) {
  for (std::int64_t i = 0; i < s.steps(s.dt); ++i) sim.step();
  const double e0 = energy(s.parameters, s.initial_state());
  return energy(s.parameters, sim.state()) / e0 - 1.0;
}

TEST(JoltTest, InfoSaysJolt560InFloatWithItsSteps) {
  const Scenario s = scenario("paper");
  const BuildResult b = build("default", s, s.dt);
  ASSERT_TRUE(b.simulation) << b.refusal;
  EXPECT_EQ(info_value(b.info, "engine_version"), "5.6.0");
  EXPECT_EQ(testing::declared_precision(b.info), testing::Precision::kFloat);
  EXPECT_EQ(info_value(b.info, "velocity_steps"), "10");
  EXPECT_EQ(info_value(b.info, "position_steps"), "2");
  const BuildResult converged = build("converged", s, s.dt);
  ASSERT_TRUE(converged.simulation) << converged.refusal;
  EXPECT_EQ(info_value(converged.info, "velocity_steps"), "30");
  EXPECT_EQ(info_value(converged.info, "position_steps"), "30");
}

// Trap (body damping, README): Jolt's bodies default to a linear and an
// angular damping of 0.05 1/s, which the driver turns off; put back
// (body_damping=0.05, what the driver reads from a fresh
// BodyCreationSettings), it takes a third of the undamped system's energy
// in 10 s, where core's step keeps it to 1e-4.
TEST(JoltTest, BodyDampingIsOffAndItsDefaultTakesAThirdOfTheEnergy) {
  const Scenario s = scenario("paper");
  const BuildResult b = build("default", s, s.dt);
  ASSERT_TRUE(b.simulation) << b.refusal;
  EXPECT_NE(info_value(b.info, "body_damping").find("Jolt's default 0.05"), std::string::npos)
      << info_value(b.info, "body_damping");
  EXPECT_LT(std::abs(relative_energy_change(*b.simulation, s)), 1e-3);
  const auto damped = build_or_fail("default", s, s.dt, {{"body_damping", "0.05"}});
  ASSERT_TRUE(damped);
  EXPECT_LT(relative_energy_change(*damped, s), -0.3);
}

// Trap (sleeping, README): a body slower than 0.03 m/s for 0.5 s falls
// asleep and freezes. Swinging 0.01 degrees, the pendulum is that slow
// throughout: with sleeping disabled it still swings from 1 s to 3 s.
TEST(JoltTest, SleepingIsDisabledSoASmallSwingGoesOn) {
  const Scenario s = scenario("paper", {{"theta0_deg", "0.01"}, {"x0", "2e-5"}});
  const auto sim = build_or_fail("default", s, s.dt);
  ASSERT_TRUE(sim);
  for (int i = 0; i < 1000; ++i) sim->step();
  double lo = sim->state().theta();
  double hi = lo;
  for (int i = 0; i < 2000; ++i) {
    sim->step();
    lo = std::min(lo, sim->state().theta());
    hi = std::max(hi, sim->state().theta());
  }
  EXPECT_GT(hi - lo, 0.5 * s.initial_state().theta());
}

// Trap (velocity clamps, README): Jolt caps a body's speed at 500 m/s and
// its rotation at 15 turns a second. A 100 m pendulum at 10 rad/s moves its
// bob at 1000 m/s: with the caps lifted it keeps its speed (the cap would
// halve it in the first step).
TEST(JoltTest, VelocityClampsAreLifted) {
  const Scenario s =
      scenario("paper", {{"L", "100"}, {"theta0_deg", "0"}, {"x0", "0"}, {"thetadot0", "10"}});
  const auto sim = build_or_fail("default", s, s.dt);
  ASSERT_TRUE(sim);
  for (int i = 0; i < 10; ++i) sim->step();
  EXPECT_GT(sim->state().thetadot(), 9.9);
}

// Trap (numerical damping of the position solver, README): the difference
// from core's step is a damping first order in dt, not float round-off: it
// falls with dt down to 3e-4 s, and below that round-off takes over and it
// grows again.
TEST(JoltTest, DifferenceFromCoresStepIsFirstOrderInDtThenRoundOff) {
  const Scenario s = scenario("paper");
  double at[4];
  const double dts[4] = {1e-2, 1e-3, 3e-4, 1e-4};
  for (int i = 0; i < 4; ++i) {
    const auto sim = build_or_fail("default", s, dts[i]);
    ASSERT_TRUE(sim);
    at[i] = theta_difference_from_core(*sim, s, dts[i]);
  }
  EXPECT_GT(at[0] / at[1], 5.0) << at[0] << " at 1e-2, " << at[1] << " at 1e-3";
  EXPECT_LT(at[0] / at[1], 20.0) << at[0] << " at 1e-2, " << at[1] << " at 1e-3";
  EXPECT_LT(at[2], at[1]);
  EXPECT_GT(at[3], at[2]) << "round-off at 1e-4: " << at[3] << ", at 3e-4: " << at[2];
}

// Trap (position steps, README): the bob leaves its circle without Jolt's
// position steps (position_steps=0), by 1e-4 m over `paper`; its two
// default steps keep it to 1e-6 m (float's resolution at the bob is 3e-8).
TEST(JoltTest, PositionStepsHoldTheBobOnItsCircle) {
  const Scenario s = scenario("paper");
  auto largest_pivot_drift = [&](const EngineOptions& options) {
    const auto sim = build_or_fail("default", s, s.dt, options);
    double worst = 0.0;
    if (!sim) return worst;
    for (std::int64_t i = 0; i < s.steps(s.dt); ++i) {
      sim->step();
      worst = std::max(worst, std::abs(sim->constraint_drift().value_or(ConstraintDrift{}).pivot));
    }
    return worst;
  };
  EXPECT_LT(largest_pivot_drift({}), 1e-6);
  EXPECT_GT(largest_pivot_drift({{"position_steps", "0"}}), 1e-5);
}

// Trap (warm start, README): the constraints start each step from their
// last impulses; set_state forgets them (and everything else), so that a run
// after a reset is the run of a fresh build, bit for bit.
TEST(JoltTest, ARunAfterSetStateIsAFreshBuildsBitForBit) {
  const Scenario s = scenario("forced");
  const auto fresh = build_or_fail("default", s, s.dt);
  const auto reused = build_or_fail("default", s, s.dt);
  ASSERT_TRUE(fresh && reused);
  reused->set_state({0.3, -0.05, 1.0, 0.4});
  for (int i = 0; i < 500; ++i) reused->step();
  reused->set_state(s.initial_state());
  for (int i = 0; i < 500; ++i) {
    fresh->step();
    reused->step();
  }
  const PlanarState a = fresh->state();
  const PlanarState b = reused->state();
  EXPECT_EQ(a.theta, b.theta);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.thetadot, b.thetadot);
  EXPECT_EQ(a.xdot, b.xdot);
}

// Trap (zero inertia, docs/engine-traps.md): the point mass is refused.
TEST(JoltTest, PointMassIsRefused) {
  const Scenario s = scenario("paper-point-mass");
  const BuildResult b = build("default", s, s.dt);
  EXPECT_FALSE(b.simulation);
  EXPECT_NE(b.refusal.find("rotational inertia"), std::string::npos) << b.refusal;
}

}  // namespace
}  // namespace modalbench
