// Tests where MuJoCo 3 (the WebAssembly module, an external engine) needs
// its own: its RK4 driven stage by stage so that every stage sees the
// spring, its agreement with MuJoCo 2.2 (the native `mujoco` engine), its
// implicit integrators, its counters, its version and its divergence.
#include <cmath>
#include <initializer_list>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "bench/run/run.h"
#include "core/integrators.h"
#include "engines/registry.h"
#include "tests/support.h"

namespace modalbench {
namespace {

std::unique_ptr<Simulation> build(const std::string& name, const Scenario& s) {
  const EngineVariant ev = find_variant(name);
  BuildResult b = ev.engine->build(s, *ev.variant, s.dt, {});
  EXPECT_TRUE(b.simulation) << name << ": " << b.refusal;
  return std::move(b.simulation);
}

Scenario scenario(const std::string& name, std::initializer_list<Override> overrides = {}) {
  return find_scenario(name, std::span<const Override>(overrides.begin(), overrides.size()));
}

// The native MuJoCo 2.2 variant, when that engine is compiled in.
std::optional<EngineVariant> native(const std::string& variant) {
  for (const EngineVariant& ev : all_variants()) {
    if (ev.engine->name == "mujoco" && ev.variant->name == variant) return ev;
  }
  return std::nullopt;
}

// The observed order of the RMS theta error against the nonlinear reference
// between dt 4e-3 and 2e-3.
double observed_order(const std::string& name, const Scenario& s) {
  const EngineVariant ev = find_variant(name);
  RunSettings coarse;
  coarse.dt = 4e-3;
  RunSettings fine;
  fine.dt = 2e-3;
  return std::log2(run(ev, s, coarse).vs_nonlinear.rms[0] / run(ev, s, fine).vs_nonlinear.rms[0]);
}

// Trap (version, README): the hello gives MuJoCo's own mj_versionString(),
// not the npm package's 0.0.7.
TEST(Mujoco3Test, VersionIsMujocosOwn) {
  const EngineVariant ev = find_variant("mujoco3:euler");
  EXPECT_EQ(ev.engine->version(), "3.3.8");
}

// Trap (RK4 stages, README): the driver runs mj_RungeKutta's step with each
// stage's mj_forward seeing the spring of its own state, so the step is the
// classical scheme, core's rk4_step, to round-off. (With the spring held in
// qfrc_applied through mjINT_RK4's stages it is first order.)
TEST(Mujoco3Test, Rk4IsTheClassicalSchemeWithTheSpringAtEveryStage) {
  const Scenario s = find_scenario("large-amplitude");
  const auto sim = build("mujoco3:rk4", s);
  ASSERT_TRUE(sim);
  EXPECT_LT(testing::max_theta_difference(*sim, s, rk4_step), 1e-13);
}

// Trap (forcing at the stage's time, README): each stage sees the forcing of
// its own time, and the damping of its own velocities.
TEST(Mujoco3Test, Rk4KeepsDampingAndForcingAtEveryStage) {
  const Scenario s = scenario("forced", {{"T0", "0.3"}, {"duration", "5"}});
  const auto sim = build("mujoco3:rk4", s);
  ASSERT_TRUE(sim);
  EXPECT_LT(testing::max_theta_difference(*sim, s, rk4_step), 1e-13);
}

// Trap (RK4 stages, README): the error falls at fourth order, on the free
// and on the forced system; a spring or a forcing held through the stages
// would make it first order.
TEST(Mujoco3Test, Rk4ErrorFallsAtFourthOrder) {
  EXPECT_NEAR(observed_order("mujoco3:rk4", find_scenario("paper")), 4.0, 0.3);
  EXPECT_NEAR(observed_order("mujoco3:rk4", find_scenario("forced")), 4.0, 0.3);
}

// MuJoCo 3.3.8 here and MuJoCo 2.2.2 natively take the same steps: every
// shared variant's states agree to round-off over the whole of `paper`,
// `damped` and `forced`, and the clocks bit for bit. implicitfast, which
// 2.2 lacks, is compared with 2.2's implicit, which it equals here.
TEST(Mujoco3Test, FollowsNativeMujocoToRoundOff) {
  if (!native("euler")) GTEST_SKIP() << "the native mujoco engine is not compiled in";
  for (const auto& [variant, native_variant] :
       {std::pair{"euler", "euler"}, std::pair{"rk4", "rk4"}, std::pair{"implicit", "implicit"},
        std::pair{"implicitfast", "implicit"}}) {
    for (const char* name : {"paper", "damped", "forced"}) {
      const Scenario s = find_scenario(name);
      const auto three = build(std::string("mujoco3:") + variant, s);
      const auto two = build(std::string("mujoco:") + native_variant, s);
      ASSERT_TRUE(three && two);
      double worst = 0.0;
      bool same_clock = true;
      for (std::int64_t i = 0; i < s.steps(s.dt); ++i) {
        three->step();
        two->step();
        worst = std::max(worst, testing::max_difference(three->state(), two->state()));
        same_clock = same_clock && three->time() == two->time();
      }
      EXPECT_LT(worst, 1e-14) << variant << " on " << name;
      EXPECT_TRUE(same_clock) << variant << " on " << name;
    }
  }
}

// Trap (implicit is Euler here, README): implicitfast factorises M + h D as
// Euler does and is Euler bit for bit; implicit, by LU of the same matrix,
// differs from it by round-off alone.
TEST(Mujoco3Test, ImplicitVariantsAreEuler) {
  for (const char* name : {"paper", "forced"}) {
    const Scenario s = find_scenario(name);
    const auto euler = build("mujoco3:euler", s);
    const auto fast = build("mujoco3:implicitfast", s);
    const auto implicit = build("mujoco3:implicit", s);
    ASSERT_TRUE(euler && fast && implicit);
    double worst = 0.0;
    bool identical = true;
    for (int i = 0; i < 10000; ++i) {
      euler->step();
      fast->step();
      implicit->step();
      identical = identical && testing::max_difference(euler->state(), fast->state()) == 0.0;
      worst = std::max(worst, testing::max_difference(euler->state(), implicit->state()));
    }
    EXPECT_TRUE(identical) << name;
    EXPECT_LT(worst, 1e-14) << name;
  }
}

// Trap (counting evaluations, engines/mujoco/README.md): MuJoCo's own count
// of mj_forward calls, 1 per step under Euler and both implicits and 4 under
// RK4, as the native adapter counts them.
TEST(Mujoco3Test, DynamicsEvaluationsAreTheSchemesForwardCalls) {
  for (const auto& [variant, per_step] :
       {std::pair{"euler", 1.0}, std::pair{"rk4", 4.0}, std::pair{"implicit", 1.0},
        std::pair{"implicitfast", 1.0}}) {
    RunSettings settings;
    settings.dt = 1e-2;
    const RunResult r =
        run(find_variant(std::string("mujoco3:") + variant), find_scenario("paper"), settings);
    double evaluations = -1.0;
    for (const auto& [key, value] : r.engine_statistics) {
      if (key == "dynamics_evaluations") evaluations = value;
    }
    EXPECT_EQ(evaluations, per_step * static_cast<double>(r.steps)) << variant;
  }
}

// Trap (bad numbers reset the state, README): with MuJoCo's autoreset off, a
// bad number stays, and the driver reports it as divergence; a new start
// clears it.
TEST(Mujoco3Test, BadNumbersAreDivergence) {
  for (const char* variant : {"euler", "rk4", "implicit", "implicitfast"}) {
    const auto sim = build(std::string("mujoco3:") + variant, find_scenario("paper"));
    ASSERT_TRUE(sim);
    sim->set_state({0.1, 0.0, 2e10, 0.0});
    sim->step();
    EXPECT_TRUE(std::isnan(sim->state().theta())) << variant;
    sim->set_state({0.1, 0.0, 0.0, 0.0});
    sim->step();
    EXPECT_TRUE(std::isfinite(sim->state().theta())) << variant;
  }
}

// Trap (zero inertia, docs/engine-traps.md): refused before MuJoCo is asked,
// with the native adapter's reason.
TEST(Mujoco3Test, RefusesTheZeroInertiaBobAsTheNativeAdapterDoes) {
  const Scenario s = find_scenario("paper-point-mass");
  const EngineVariant ev = find_variant("mujoco3:euler");
  const BuildResult b = ev.engine->build(s, *ev.variant, s.dt, {});
  EXPECT_FALSE(b.simulation);
  EXPECT_NE(b.refusal.find("MuJoCo needs positive rotational inertia"), std::string::npos)
      << b.refusal;
  if (const auto n = native("euler")) {
    EXPECT_EQ(b.refusal, n->engine->build(s, *n->variant, s.dt, {}).refusal);
  }
}

}  // namespace
}  // namespace modalbench
