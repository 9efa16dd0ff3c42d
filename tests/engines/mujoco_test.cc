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
#include "tests/engines/ball_joint_checks.h"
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

// ---------------------------------------------------------------------------
// The ball joint (the spherical system, Joint::kBall): MuJoCo's `ball` joint,
// a unit quaternion in qpos and the body's angular velocity in qvel.
// ---------------------------------------------------------------------------

namespace ball = testing::ball;

constexpr const char* kBallVariants[] = {"mujoco:euler", "mujoco:rk4", "mujoco:implicit"};

// set_state takes (theta, phi, x and rates), state() gives them back from
// the quaternion and the angular velocity, with no spin.
TEST(MujocoBallTest, StateReadsBack) {
  const State pose{0.4, -0.3, 0.03, -0.8, 0.5, 0.2};
  for (const char* variant : kBallVariants) {
    const auto sim = ball::build(variant, ball::spherical(), 1e-3);
    ASSERT_TRUE(sim);
    EXPECT_EQ(sim->state().dof(), 3u);
    sim->set_state(pose);
    const State back = sim->state();
    for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(back[i], pose[i], 1e-14) << variant << " " << i;
    EXPECT_LT(std::abs(sim->spin()), 1e-15) << variant;
  }
}

// From a planar start (phi0 = phidot0 = 0) the ball joint turns about the
// hinge's axis alone, where MuJoCo's quaternion update (the exponential of
// the new angular velocity) is the hinge's angle update: the same run to
// round-off. Measured over 10 s: euler 5.7e-16 rad, rk4 7.9e-16, implicit
// 6.4e-16 in theta; phi stays exactly 0.
TEST(MujocoBallTest, PlanarStartIsTheHingeRun) {
  for (const char* variant : kBallVariants) {
    const ball::PlanarStartDifference d = ball::ball_vs_hinge(variant);
    EXPECT_LT(d.theta, 1e-14) << variant;
    EXPECT_LT(d.x, 1e-14) << variant;
    EXPECT_EQ(d.phi, 0.0) << variant;
  }
}

// Euler and implicit converge at first order on the spherical scenario
// (end-of-run error at 2 s, dt 2e-3, 1e-3, 5e-4: 1.20e-4, 5.98e-5, 2.98e-5).
TEST(MujocoBallTest, FirstOrderVariantsConvergeAtFirstOrder) {
  for (const char* variant : {"mujoco:euler", "mujoco:implicit"}) {
    const std::vector<double> e =
        ball::errors_at(variant, ball::spherical(), {2e-3, 1e-3, 5e-4}, 2.0);
    ASSERT_EQ(e.size(), 3u);
    EXPECT_NEAR(e[0] / e[1], 2.0, 0.1) << variant;
    EXPECT_NEAR(e[1] / e[2], 2.0, 0.1) << variant;
  }
}

// Trap (RK4 on a ball joint is second order, README): MuJoCo 2.2's RK4
// builds each stage's quaternion as q0 times the exponential of the
// weighted sum of the stages' body-frame angular velocities, without the
// correction for their not commuting: exact while the rotation keeps one
// axis (the phi-only start: ratio 16 per halving, fourth order) and second
// order as soon as the axis turns (the spherical start: 7.3, 5.1, 4.3, 4.1
// from dt 1e-2 to 6.25e-4; the spring is not the cause, a conical swing
// without it gives 4.2, 4.05, 4.02, 4.01).
TEST(MujocoBallTest, Rk4IsSecondOrderOnTheBallJointWhenTheAxisTurns) {
  const std::vector<double> turning =
      ball::errors_at("mujoco:rk4", ball::spherical(), {2.5e-3, 1.25e-3, 6.25e-4}, 2.0);
  ASSERT_EQ(turning.size(), 3u);
  EXPECT_NEAR(turning[1] / turning[2], 4.0, 0.3);
  const std::vector<double> fixed_axis =
      ball::errors_at("mujoco:rk4", ball::spherical(0.0, 10.0, 0.0), {1e-2, 5e-3, 2.5e-3}, 2.0);
  ASSERT_EQ(fixed_axis.size(), 3u);
  EXPECT_NEAR(fixed_axis[0] / fixed_axis[1], 16.0, 1.0);
  EXPECT_NEAR(fixed_axis[1] / fixed_axis[2], 16.0, 1.0);
}

// No moment about the rod acts, so the spin stays 0. Every variant keeps it
// to round-off: their rotation update turns the body about the new angular
// velocity itself, which keeps omega . u. Largest |spin| measured (rad/s):
// euler 3.0e-15 on spherical and 1.2e-13 on spherical-large, rk4 9.5e-16
// and 7.0e-14, implicit 2.0e-15 and 9.2e-14.
TEST(MujocoBallTest, SpinStaysZero) {
  for (const char* variant : kBallVariants) {
    EXPECT_LT(ball::max_spin(variant, ball::spherical()), 1e-14) << variant;
    EXPECT_LT(ball::max_spin(variant, ball::spherical_large()), 1e-12) << variant;
  }
}

// The out-of-plane frequency: from a phi-only start of 3 deg the system is
// a plain pendulum in phi, whose exact period is 4 K(sin 1.5 deg) /
// omega_phi = 1.269124 s (2 pi / omega_phi = 1.268907 s; the 1.7e-4 between
// them is the amplitude's). rk4 measures it to 6e-12; euler and implicit
// 1.02e-6 short, the symplectic Euler's phase error omega_phi^2 dt^2 / 24.
TEST(MujocoBallTest, OutOfPlanePeriod) {
  const Parameters p = ball::spherical().parameters;
  const double w = ball::omega_phi(p);
  EXPECT_LT(std::abs(ball::phi_period_error("mujoco:rk4")), 1e-10);
  for (const char* variant : {"mujoco:euler", "mujoco:implicit"}) {
    EXPECT_NEAR(ball::phi_period_error(variant), -w * w * 1e-6 / 24.0, 2e-8) << variant;
  }
}

// Euler and implicit are core's semi-implicit Euler on the hinge; on the
// ball they are not core's general semi_implicit_euler_step in (theta, phi):
// they step the angular velocity, then turn the quaternion by it (the
// exponential map: symplectic Euler on the rotation group), not theta and
// phi by their own rates. The same from a planar start (5.7e-16 rad over 10
// s); 6.7e-6 rad apart on spherical and 3.0e-3 on spherical-large, against
// errors of 1.2e-4 rad from the reference: another first-order scheme.
TEST(MujocoBallTest, FirstOrderVariantsAreNotCoreSieInThetaPhi) {
  for (const char* variant : {"mujoco:euler", "mujoco:implicit"}) {
    EXPECT_LT(ball::difference_from_core_sie(variant, ball::spherical(5.0, 0.0)), 1e-14);
    const double apart = ball::difference_from_core_sie(variant, ball::spherical());
    EXPECT_GT(apart, 3e-6) << variant;
    EXPECT_LT(apart, 1e-5) << variant;
  }
}

// The ball joint's spring (its moment from d->xmat) and its read-back (the
// quaternion and the angular velocity into a State held inline) allocate
// nothing either, nor does spin().
TEST(MujocoBallTest, StepAndReadBackAllocateNothing) {
  for (const char* variant : kBallVariants) {
    const auto sim = ball::build(variant, ball::spherical(), 1e-3);
    ASSERT_TRUE(sim);
    const long before = testing::allocations();
    double sum = 0.0;
    for (int i = 0; i < 1000; ++i) {
      sim->step();
      sum += sim->state().q(1) + sim->spin() + sim->time();
    }
    EXPECT_EQ(testing::allocations() - before, 0) << variant;
    EXPECT_TRUE(std::isfinite(sum));
  }
}

// F0 on the cart (2 N at 5 rad/s), from d->time at every stage, as on the
// hinge: against the forced reference rk4 is 2.1e-9 rad rms in theta and
// 1.0e-8 in phi, euler 1.1e-4 and 9.1e-5 (the unforced figures' size).
TEST(MujocoBallTest, ForcingOnTheCart) {
  const ball::RunSummary rk4 = ball::run_summary("mujoco:rk4", ball::spherical_forced());
  const ball::RunSummary euler = ball::run_summary("mujoco:euler", ball::spherical_forced());
  EXPECT_LT(std::max(rk4.rms_theta, rk4.rms_phi), 2e-8);
  EXPECT_LT(std::max(euler.rms_theta, euler.rms_phi), 2.2e-4);
}

TEST(MujocoBallTest, RefusesT0) {
  Scenario s = ball::spherical();
  s.parameters.T0 = 0.1;
  s.parameters.Omega = 5.0;
  const EngineVariant ev = find_variant("mujoco:euler");
  const BuildResult b = ev.engine->build(s, *ev.variant, s.dt, {});
  EXPECT_FALSE(b.simulation);
  EXPECT_NE(b.refusal.find("spin about the rod"), std::string::npos) << b.refusal;
}

// Every variant at dt 1e-3 on spherical, spherical-large and
// spherical-damped against core's equations under RK4 at 1e-5 (measured;
// the bounds are about twice that). euler and implicit: rms theta 1.09e-4,
// phi 9.26e-5 rad on spherical; 8.22e-4, 6.14e-4 on spherical-large;
// energy drift 2.3e-3, 2.6e-3. rk4: 1.24e-9, 2.27e-9 on spherical; 5.0e-7,
// 6.6e-7 on spherical-large (its second order on the ball); drift 1.4e-10,
// 8.0e-9.
TEST(MujocoBallTest, RunsTheSphericalScenarios) {
  struct Expected {
    const char* variant;
    double rms_spherical, rms_large, drift_spherical, drift_large, rms_damped;
  };
  for (const Expected& e : {Expected{"mujoco:euler", 2.2e-4, 1.7e-3, 4.6e-3, 5.2e-3, 8e-5},
                            Expected{"mujoco:rk4", 4.6e-9, 1.4e-6, 3e-10, 1.6e-8, 1.3e-9},
                            Expected{"mujoco:implicit", 2.2e-4, 1.7e-3, 4.6e-3, 5.2e-3, 8e-5}}) {
    const ball::RunSummary small = ball::run_summary(e.variant, ball::spherical());
    const ball::RunSummary large = ball::run_summary(e.variant, ball::spherical_large());
    const ball::RunSummary damped = ball::run_summary(e.variant, ball::spherical_damped());
    EXPECT_LT(std::max(small.rms_theta, small.rms_phi), e.rms_spherical) << e.variant;
    EXPECT_LT(std::max(large.rms_theta, large.rms_phi), e.rms_large) << e.variant;
    EXPECT_LT(small.energy_drift, e.drift_spherical) << e.variant;
    EXPECT_LT(large.energy_drift, e.drift_large) << e.variant;
    EXPECT_LT(std::max(damped.rms_theta, damped.rms_phi), e.rms_damped) << e.variant;
  }
}

}  // namespace
}  // namespace modalbench
