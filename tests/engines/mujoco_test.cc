// Tests where MuJoCo differs from the other engines: its RK4 with the spring
// at every stage, its implicit integrator, its process-wide passive-force
// callback, its state reset on bad numbers, and how each integrator treats
// the joints' damping and the forcing.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <span>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "bench/run/run.h"
#include "core/integrators.h"
#include "engines/registry.h"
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

Scenario scenario(const std::string& name, std::initializer_list<Override> overrides = {}) {
  return find_scenario(name, std::span<const Override>(overrides.begin(), overrides.size()));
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
  EXPECT_NEAR(euler->state().theta(), implicit->state().theta(), 1e-14);
  EXPECT_NEAR(euler->state().x(), implicit->state().x(), 1e-14);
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
  EXPECT_TRUE(std::isnan(sim->state().theta()));
  sim->set_state({0.1, 0.0, 0.0, 0.0});  // a new start clears it
  sim->step();
  EXPECT_TRUE(std::isfinite(sim->state().theta()));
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
      sum += sim->state().theta() + sim->time();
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

// ---------------------------------------------------------------------------
// Damping and forcing
// ---------------------------------------------------------------------------

// `forced` with a torque on the pendulum as well, at a step large enough
// (1e-2 s) that the explicit and the implicit damping differ far above
// round-off: both forcings, both dampers.
Scenario forced_both_ways() { return scenario("forced", {{"T0", "0.3"}, {"dt", "0.01"}}); }

// Steps `sim` and `step(parameters, state, dt, t)` side by side through the
// scenario from its initial state, t = k dt rather than the engine's clock
// (testing::max_theta_difference steps core at the engine's own time).
template <typename Step>
double max_theta_difference_at_k_dt(Simulation& sim, const Scenario& s, Step step) {
  PlanarState q = s.initial_state();
  double worst = 0.0;
  for (std::int64_t i = 0; i < s.steps(s.dt); ++i) {
    q = step(s.parameters, q, s.dt, static_cast<double>(i) * s.dt);
    sim.step();
    worst = std::max(worst, std::abs(sim.state().theta() - q.theta));
  }
  return worst;
}

// A moving state away from rest, so that both dampers act.
constexpr PlanarState kMoving{0.1, 0.02, 0.5, -0.3};

// Steps `sim` `n` times from kMoving; at each step compares the engine's new
// state with `expected` and `other` (core steps) taken from the engine's own
// state before it, at its time. Returns the largest differences (any
// coordinate) from each.
template <typename Expected, typename Other>
std::pair<double, double> one_step_differences(Simulation& sim, const Parameters& p, double dt,
                                               int n, Expected expected, Other other) {
  sim.set_state(kMoving);
  double from_expected = 0.0;
  double from_other = 0.0;
  auto worst = [](const PlanarState& a, const PlanarState& b) {
    return std::max({std::abs(a.theta - b.theta), std::abs(a.x - b.x),
                     std::abs(a.thetadot - b.thetadot), std::abs(a.xdot - b.xdot)});
  };
  for (int i = 0; i < n; ++i) {
    const PlanarState before = sim.state();
    const double t = sim.time();
    sim.step();
    from_expected = std::max(from_expected, worst(sim.state(), expected(p, before, dt, t)));
    from_other = std::max(from_other, worst(sim.state(), other(p, before, dt, t)));
  }
  return {from_expected, from_other};
}

// MuJoCo 2.2's Euler integrates dof damping implicitly: it factorises
// M + h D and solves for the accelerations, so the new velocities are
// (M v + h f) / (M + h C), core's semi_implicit_euler_implicit_damping_step;
// the forcing is that of the step's start (d->time there). `implicit` does
// the same here: the damping is this model's only velocity-dependent force.
// The explicit-damping step differs by 5e-5 at this step.
TEST(MujocoTest, EulerAndImplicitIntegrateTheDampingImplicitly) {
  const Scenario s = forced_both_ways();
  for (const char* variant : {"euler", "implicit"}) {
    const auto sim = build(variant, s);
    ASSERT_TRUE(sim);
    const auto [implicit, explicit_] =
        one_step_differences(*sim, s.parameters, s.dt, 5, semi_implicit_euler_implicit_damping_step,
                             semi_implicit_euler_step);
    EXPECT_LT(implicit, 1e-15) << variant;  // measured: 0, bit for bit
    EXPECT_GT(explicit_, 1e-6) << variant;  // measured: 5.2e-5
    EXPECT_EQ(find_variant(std::string("mujoco:") + variant).variant->damping,
              DampingScheme::kImplicit);
  }
}

// Over `damped` and `forced` (shortened to 5 s), Euler and implicit follow
// core's implicit-damping step within their scheme tolerance, and not the
// explicit-damping one. Measured: 2.8e-15 (damped) and 2.3e-15 rad (forced)
// from the implicit step, 1.0e-4 and 4.8e-5 rad from the explicit one.
TEST(MujocoTest, EulerAndImplicitFollowTheImplicitDampingStepOnDampedAndForced) {
  for (const char* name : {"damped", "forced"}) {
    const Scenario s = scenario(name, {{"duration", "5"}});
    for (const char* variant : {"euler", "implicit"}) {
      const EngineVariant ev = find_variant(std::string("mujoco:") + variant);
      const auto implicit = build(variant, s);
      const auto explicit_ = build(variant, s);
      ASSERT_TRUE(implicit && explicit_);
      const double to_implicit =
          testing::max_theta_difference(*implicit, s, semi_implicit_euler_implicit_damping_step);
      const double to_explicit =
          testing::max_theta_difference(*explicit_, s, semi_implicit_euler_step);
      EXPECT_LT(to_implicit, ev.variant->checks.scheme_tolerance) << name << " " << variant;
      EXPECT_GT(to_explicit, 100 * ev.variant->checks.scheme_tolerance) << name << " " << variant;
    }
  }
}

// The times the passive-force callback sees: the adapter's callback wrapped
// by one that records d->time. One RK4 step of h from t = 0 evaluates the
// forces at 0 (mj_step's mj_forward, RK4's first stage), h/2, h/2 and h.
std::vector<double> g_callback_times;
mjfGeneric g_adapter_callback = nullptr;
void recording_callback(const mjModel* m, mjData* d) {
  g_callback_times.push_back(d->time);
  g_adapter_callback(m, d);
}

TEST(MujocoTest, Rk4EvaluatesTheForcingAtEachStagesTime) {
  const Scenario s = forced_both_ways();
  const auto sim = build("rk4", s);
  ASSERT_TRUE(sim);
  ASSERT_NE(mjcb_passive, nullptr);
  g_adapter_callback = mjcb_passive;
  g_callback_times.clear();
  g_callback_times.reserve(16);
  mjcb_passive = &recording_callback;
  sim->step();
  const double t1 = sim->time();
  sim->step();
  mjcb_passive = g_adapter_callback;
  const double h = s.dt;
  EXPECT_EQ(g_callback_times, (std::vector<double>{0.0, 0.5 * h, 0.5 * h, h, t1, t1 + 0.5 * h,
                                                   t1 + 0.5 * h, t1 + h}));
  EXPECT_EQ(t1, h);
}

// MuJoCo's RK4 with dof damping and the forcing in the callback is core's
// rk4_step with each stage at its own time (damping at every stage): to
// round-off over 5 s of `forced` with both forcings. Its observed order on
// `forced` against the nonlinear reference, between dt 4e-3 and 2e-3, is 4.
TEST(MujocoTest, Rk4KeepsDampingAndForcingAtEveryStage) {
  const Scenario s = scenario("forced", {{"T0", "0.3"}, {"duration", "5"}});
  const auto sim = build("rk4", s);
  ASSERT_TRUE(sim);
  EXPECT_LT(testing::max_theta_difference(*sim, s, rk4_step), 1e-13);  // measured: 1.9e-16

  const EngineVariant ev = find_variant("mujoco:rk4");
  RunSettings coarse;
  coarse.dt = 4e-3;
  RunSettings fine;
  fine.dt = 2e-3;
  const Scenario forced = scenario("forced");
  const double order = std::log2(run(ev, forced, coarse).vs_nonlinear.rms[0] /
                                 run(ev, forced, fine).vs_nonlinear.rms[0]);
  EXPECT_NEAR(order, 4.0, 0.3);  // measured: 4.002
}

// MuJoCo's clock adds dt at every step (3.4e-12 s short of 20 s after 2e4
// steps of 1e-3) and the forcing is evaluated at it. Against core's step at
// the engine's own time Euler is round-off over the whole of `forced`;
// against core's at k dt, the clock's drift shows (measured: 3.7e-15 and
// 6.4e-13 rad). The harness evaluates the references at the engine's time,
// so the drift costs no accuracy.
TEST(MujocoTest, ForcingIsEvaluatedAtMujocosOwnClock) {
  const Scenario s = scenario("forced");
  const auto at_engine_time = build("euler", s);
  const auto at_k_dt = build("euler", s);
  ASSERT_TRUE(at_engine_time && at_k_dt);
  EXPECT_LT(
      testing::max_theta_difference(*at_engine_time, s, semi_implicit_euler_implicit_damping_step),
      1e-14);
  EXPECT_GT(max_theta_difference_at_k_dt(*at_k_dt, s, semi_implicit_euler_implicit_damping_step),
            1e-13);
  EXPECT_NE(at_k_dt->time(), static_cast<double>(s.steps(s.dt)) * s.dt);
}

TEST(MujocoTest, InfoSaysHowDampingAndForcingAreBuilt) {
  const EngineVariant ev = find_variant("mujoco:euler");
  const BuildResult damped = ev.engine->build(scenario("forced"), *ev.variant, 1e-3, {});
  ASSERT_TRUE(damped.simulation);
  EXPECT_EQ(testing::info_value(damped.info, "joint_damping"),
            "hinge 0.1, slide 1 (the joints' damping attribute)");
  EXPECT_NE(testing::info_value(damped.info, "forcing").find("d->time"), std::string::npos);
  const BuildResult paper = ev.engine->build(scenario("paper"), *ev.variant, 1e-3, {});
  EXPECT_EQ(testing::info_value(paper.info, "joint_damping"), "0");
  EXPECT_EQ(testing::info_value(paper.info, "forcing"), "none");
}

}  // namespace
}  // namespace modalbench

namespace modalbench {
namespace {

// The dynamics evaluations are MuJoCo's own count of mj_forward calls:
// one per step under Euler and implicit, four under RK4 (mj_step's own and
// RK4's three further stages), on the undamped and the damped system alike;
// counted from set_state(), whose own mj_forward is left out.
TEST(MujocoTest, DynamicsEvaluationsAreTheSchemesForwardCalls) {
  for (const char* name : {"paper", "damped"}) {
    for (const auto& [variant, per_step] :
         {std::pair{"euler", 1.0}, std::pair{"rk4", 4.0}, std::pair{"implicit", 1.0}}) {
      const auto sim = build(variant, find_scenario(name));
      ASSERT_TRUE(sim);
      EXPECT_EQ(testing::statistic(*sim, "dynamics_evaluations"), 0.0) << variant;
      for (int i = 0; i < 250; ++i) sim->step();
      EXPECT_EQ(testing::statistic(*sim, "dynamics_evaluations"), 250 * per_step)
          << variant << " on " << name;
      sim->set_state(find_scenario(name).initial_state());
      sim->step();
      EXPECT_EQ(testing::statistic(*sim, "dynamics_evaluations"), per_step) << variant;
    }
  }
}

}  // namespace
}  // namespace modalbench
