// Tests where MuJoCo differs from the other engines: its RK4 with the spring
// at every stage, its implicit integrator, its process-wide passive-force
// callback, and its state reset on bad numbers.
#include <cmath>
#include <cstdlib>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "core/integrators.h"
#include "engines/registry.h"
#include "engines/run.h"
#include "tests/engines/allocation_counter.h"
#include "tests/support.h"

namespace modalbench {
namespace {

std::unique_ptr<Simulation> build(const std::string& variant, const Scenario& s) {
  const EngineVariant ev = find_variant("mujoco:" + variant);
  BuildResult b = ev.engine->build(s, *ev.variant, s.dt, {});
  EXPECT_TRUE(b.simulation) << b.refusal;
  return std::move(b.simulation);
}

// MuJoCo's RK4 is the classical scheme on (q, qdot): with the spring
// evaluated at every stage it is core's rk4_step to round-off. (Held
// through the stages, as qfrc_applied would be, it would be first order.)
TEST(MujocoTest, Rk4IsTheClassicalSchemeWithTheSpringAtEveryStage) {
  const Scenario s = find_scenario("large-amplitude");
  const auto sim = build("rk4", s);
  ASSERT_TRUE(sim);
  // Measured: 2e-15 rad over 10 s of large-amplitude.
  EXPECT_LT(testing::max_theta_difference(*sim, s, rk4_step), 1e-13);
}

// Without damping, MuJoCo's implicit integrator is its Euler.
TEST(MujocoTest, ImplicitEqualsEulerWithoutDamping) {
  const Scenario s = find_scenario("paper");
  const auto euler = build("euler", s);
  const auto implicit = build("implicit", s);
  ASSERT_TRUE(euler && implicit);
  for (int i = 0; i < 10000; ++i) {
    euler->step();
    implicit->step();
  }
  EXPECT_NEAR(euler->state().theta, implicit->state().theta, 1e-14);
  EXPECT_NEAR(euler->state().x, implicit->state().x, 1e-14);
}

// mjcb_passive is one pointer for the process: each model must still get
// its own spring, read from the model, soft and stiff alike. (That models in
// parallel threads keep their own is the conformance suite's, for every
// engine.)
TEST(MujocoTest, EachModelGetsItsOwnSpring) {
  const EngineVariant rk4 = find_variant("mujoco:rk4");
  EXPECT_LT(run(rk4, find_scenario("paper"), {}).vs_nonlinear.rms_normalized[0], 1e-9);
  EXPECT_LT(run(rk4, find_scenario("stiff"), {}).vs_nonlinear.rms_normalized[0], 1e-6);
}

// MuJoCo answers a bad number in the state (non-finite, or beyond 1e10) by
// resetting it to the initial pose with a warning: the adapter must report
// that as divergence, not as a trajectory that starts again.
TEST(MujocoTest, StateResetOnBadNumbersIsDivergence) {
  const auto sim = build("euler", find_scenario("paper"));
  ASSERT_TRUE(sim);
  sim->set_state({0.1, 0.0, 2e10, 0.0});
  sim->step();
  EXPECT_TRUE(std::isnan(sim->state().theta));
  sim->set_state({0.1, 0.0, 0.0, 0.0});  // a new start clears it
  sim->step();
  EXPECT_TRUE(std::isfinite(sim->state().theta));
}

TEST(MujocoTest, UnstableStepIsDivergence) {
  for (const char* variant : {"euler", "rk4", "implicit"}) {
    RunSettings settings;
    settings.dt = 0.1;
    const RunResult r =
        run(find_variant(std::string("mujoco:") + variant), find_scenario("stiff"), settings);
    EXPECT_TRUE(r.diverged) << variant;
    EXPECT_LT(r.steps, r.planned_steps) << variant;
  }
}

// MuJoCo is C and allocates nothing in mj_step: any C++ allocation while
// stepping is the adapter's.
TEST(MujocoTest, StepAndReadBackAllocateNothing) {
  for (const char* variant : {"euler", "rk4", "implicit"}) {
    const auto sim = build(variant, find_scenario("paper"));
    ASSERT_TRUE(sim);
    const long before = testing::allocations();
    double sum = 0.0;
    for (int i = 0; i < 1000; ++i) {
      sim->step();
      sum += sim->state().theta + sim->time();
    }
    EXPECT_EQ(testing::allocations() - before, 0) << variant;
    EXPECT_TRUE(std::isfinite(sum));
  }
}

// Trap (default sizes, README): MuJoCo's default njmax and nconmax size
// mjData for 500 constraint rows and 100 contacts (about 13 MB, allocated
// and cleared for every model); this model has neither. Counted through
// MuJoCo's own allocation hooks.
std::size_t g_mujoco_bytes = 0;
void* counting_malloc(std::size_t size) {
  g_mujoco_bytes += size;
  return std::aligned_alloc(64, (size + 63) / 64 * 64);
}
void counting_free(void* p) { std::free(p); }

TEST(MujocoTest, AModelAllocatesWhatTwoBodiesNeed) {
  mju_user_malloc = &counting_malloc;
  mju_user_free = &counting_free;
  g_mujoco_bytes = 0;
  {
    const auto sim = build("rk4", find_scenario("paper"));
    ASSERT_TRUE(sim);
    sim->step();
  }
  mju_user_malloc = nullptr;
  mju_user_free = nullptr;
  EXPECT_GT(g_mujoco_bytes, 0U);
  EXPECT_LT(g_mujoco_bytes, std::size_t{1} << 20) << "bytes MuJoCo allocated for one model";
}

TEST(MujocoTest, RefusesTheZeroInertiaBobBeforeCallingMujoco) {
  const EngineVariant ev = find_variant("mujoco:euler");
  const Scenario s = find_scenario("paper-point-mass");
  const BuildResult b = ev.engine->build(s, *ev.variant, s.dt, {});
  EXPECT_FALSE(b.simulation);
  EXPECT_NE(b.refusal.find("positive rotational inertia"), std::string::npos) << b.refusal;
}

TEST(MujocoTest, InfoNamesVersionPrecisionAndIntegrator) {
  const EngineVariant ev = find_variant("mujoco:rk4");
  const BuildResult b = ev.engine->build(find_scenario("paper"), *ev.variant, 1e-3, {});
  ASSERT_TRUE(b.simulation);
  EngineInfo expected_keys = {{"engine_version", ""}, {"precision", ""}, {"integrator", "RK4"}};
  for (const auto& [key, value] : expected_keys) {
    bool found = false;
    for (const auto& [k, v] : b.info) {
      if (k != key) continue;
      found = true;
      if (!value.empty()) {
        EXPECT_EQ(v, value);
      }
    }
    EXPECT_TRUE(found) << key;
  }
  EXPECT_EQ(b.info[0].second.rfind("2.", 0), 0u) << b.info[0].second;
  EXPECT_EQ(b.info[1].second.rfind("double", 0), 0u) << b.info[1].second;
}

}  // namespace
}  // namespace modalbench
