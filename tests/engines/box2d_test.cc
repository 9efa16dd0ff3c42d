// The Box2D adapter's own traps (engines/box2d/README.md, Traps): each test
// checks an analytic or core answer that the trap would break, or shows,
// through engines/box2d/box2d_traps.h, what Box2D does without the
// adapter's safeguard.
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "bench/run/run.h"
#include "core/integrators.h"
#include "core/metrics.h"
#include "engines/box2d/box2d_traps.h"
#include "engines/registry.h"
#include "tests/engines/allocation_counter.h"
#include "tests/engines/precision.h"
#include "tests/support.h"

namespace modalbench {
namespace {

namespace traps = engines::box2d::traps;
using modalbench::testing::info_value;
using modalbench::testing::statistic;

Scenario scenario(const std::string& name, std::initializer_list<Override> overrides = {}) {
  return find_scenario(name, std::span<const Override>(overrides.begin(), overrides.size()));
}

BuildResult build(const std::string& variant, const Scenario& s, double dt,
                  const EngineOptions& options = {}) {
  const EngineVariant ev = find_variant("box2d:" + variant);
  return ev.engine->build(s, *ev.variant, dt, options);
}

std::unique_ptr<Simulation> build_or_fail(const std::string& variant, const Scenario& s, double dt,
                                          const EngineOptions& options = {}) {
  BuildResult b = build(variant, s, dt, options);
  EXPECT_TRUE(b.simulation) << b.refusal;
  return std::move(b.simulation);
}

// Positions first, then velocities from the forces at the new positions:
// the other symplectic Euler, which an engine that moves positions before
// velocities gives with the forces set before the step.
PlanarState positions_first_euler_step(const Parameters& p, const PlanarState& s, double dt,
                                       double t) {
  PlanarState q = s;
  q.theta += dt * s.thetadot;
  q.x += dt * s.xdot;
  const Accelerations a = accelerations(p, PlanarState{q.theta, q.x, s.thetadot, s.xdot}, t + dt);
  q.thetadot += dt * a.theta;
  q.xdot += dt * a.x;
  return q;
}

// The variant's scheme tolerance for box2d:step (both variants declare one).
double scheme_tolerance() { return find_variant("box2d:step").variant->checks.scheme_tolerance; }

TEST(Box2dTest, InfoSaysBox2d241InFloatWithItsIterations) {
  const Scenario s = scenario("paper");
  const BuildResult step = build("step", s, s.dt);
  ASSERT_TRUE(step.simulation) << step.refusal;
  // Debian's 2.4.1 library says 2.4.0 in b2_version (so does upstream's
  // 2.4.1 source): the version is the CMake package's, and both are said.
  EXPECT_EQ(info_value(step.info, "engine_version"), "2.4.1");
  EXPECT_EQ(info_value(step.info, "b2_version"), "2.4.0");
  EXPECT_EQ(testing::declared_precision(step.info), testing::Precision::kFloat);
  EXPECT_EQ(info_value(step.info, "velocity_iterations"), "8");
  EXPECT_EQ(info_value(step.info, "position_iterations"), "3");
  EXPECT_EQ(info_value(step.info, "sleeping"), "off (world and bodies)");
  const BuildResult converged = build("converged", s, s.dt);
  EXPECT_EQ(info_value(converged.info, "velocity_iterations"), "100");
  EXPECT_EQ(info_value(converged.info, "position_iterations"), "100");
  const BuildResult set =
      build("step", s, s.dt, {{"velocity_iterations", "2"}, {"position_iterations", "0"}});
  EXPECT_EQ(info_value(set.info, "velocity_iterations"), "2");
  EXPECT_EQ(info_value(set.info, "position_iterations"), "0");
  EXPECT_THROW(build("step", s, s.dt, {{"velocity_iterations", "0"}}), InputError);
}

// Trap (float, README): b2World::Step takes dt as a float, so the engine's
// clock is steps * float(dt), multiplied, not summed.
TEST(Box2dTest, TimeIsStepsTimesDtAsAFloat) {
  const Scenario s = scenario("paper");
  const auto sim = build_or_fail("step", s, 1e-3);
  ASSERT_TRUE(sim);
  for (int i = 0; i < 1000; ++i) sim->step();
  const double h = static_cast<double>(static_cast<float>(1e-3));
  EXPECT_EQ(sim->time(), 1000.0 * h);
  EXPECT_NE(h, 1e-3);
  EXPECT_NEAR(sim->time(), 1.0, 1e-7);
}

// Trap (scheme, README): b2World::Step integrates the velocities from the
// applied forces, then the positions from the new velocities, so forces set
// from the step's starting state make it core's semi_implicit_euler_step
// (velocities first). Over 10 s of `paper` at dt 1e-3 it is within the
// declared tolerance of that scheme, and far beyond it from the two schemes
// a force-timing bug would give: the positions-first symplectic Euler and
// explicit Euler.
TEST(Box2dTest, StepIsVelocitiesFirstSemiImplicitEuler) {
  const Scenario s = scenario("paper");
  for (const char* variant : {"step", "converged"}) {
    const auto sim = build_or_fail(variant, s, s.dt);
    ASSERT_TRUE(sim);
    const testing::ThetaDifferences d = testing::max_theta_differences(
        *sim, s, semi_implicit_euler_step, positions_first_euler_step);
    sim->set_state(s.initial_state());
    const double explicit_euler = testing::max_theta_difference(
        *sim, s, [](const Parameters& p, const PlanarState& q, double dt, double t) {
          return explicit_euler_step(p, q, dt, t);
        });
    RecordProperty(fmt::format("{}_velocities_first", variant), fmt::format("{:.3e}", d.first));
    RecordProperty(fmt::format("{}_positions_first", variant), fmt::format("{:.3e}", d.second));
    RecordProperty(fmt::format("{}_explicit_euler", variant),
                   fmt::format("{:.3e}", explicit_euler));
    EXPECT_LE(d.first, scheme_tolerance()) << variant;
    EXPECT_GT(d.second, 10 * scheme_tolerance()) << variant;
    EXPECT_GT(explicit_euler, 10 * scheme_tolerance()) << variant;
  }
}

// Trap (numerical damping, README): the difference from core's step
// (9.3e-6 rad over 10 s of `paper` at dt 1e-3) is not round-off: Box2D's
// maximal-coordinate step loses energy that core's step keeps, by an amount
// proportional to dt (a first-order numerical damping, which ODE's
// dWorldStep does not show), until float round-off takes over below dt
// 1e-4: there the energy error beyond core's is as large as at 1e-3, and of
// the other sign.
TEST(Box2dTest, DifferenceFromCoresStepIsADampingOfOrderDtThenRoundOff) {
  const auto energy_beyond_core = [](double dt) {
    const Scenario s = scenario("paper");
    RunSettings settings;
    settings.dt = dt;
    const RunResult r = run(find_variant("box2d:step"), s, settings);
    PlanarState q = s.initial_state();
    for (std::int64_t i = 0; i < s.steps(dt); ++i)
      q = semi_implicit_euler_step(s.parameters, q, dt);
    const double e0 = energy(s.parameters, s.initial_state());
    return r.energy.final_value - (energy(s.parameters, q) - e0) / e0;
  };
  const double e2 = energy_beyond_core(1e-2);
  const double e3 = energy_beyond_core(1e-3);
  const double e4 = energy_beyond_core(1e-4);
  RecordProperty("energy_beyond_core_dt_1e-2", fmt::format("{:.3e}", e2));
  RecordProperty("energy_beyond_core_dt_1e-3", fmt::format("{:.3e}", e3));
  RecordProperty("energy_beyond_core_dt_1e-4", fmt::format("{:.3e}", e4));
  EXPECT_LT(e2, 0.0);
  EXPECT_LT(e3, 0.0);
  EXPECT_NEAR(e2 / e3, 10.0, 3.0);              // first order in dt
  EXPECT_GT(std::abs(e4), 0.3 * std::abs(e3));  // not a tenth: round-off
  // The theta difference itself, over 2 s, is at float's level or above,
  // far above double's round-off (1e-13 in the double engines) and far
  // below a force or timing error (1e-4).
  const Scenario coarse = scenario("paper", {{"duration", "2"}});
  const auto sim = build_or_fail("step", coarse, coarse.dt);
  ASSERT_TRUE(sim);
  const double at_coarse = testing::max_theta_difference(*sim, coarse, semi_implicit_euler_step);
  RecordProperty("theta_difference_2s_dt_1e-3", fmt::format("{:.3e}", at_coarse));
  EXPECT_GT(at_coarse, 1e-8);
  EXPECT_LT(at_coarse, 1e-5);
}

// Trap (numerical damping, README): where the damping comes from. Without
// its position solver Box2D is ODE's dWorldStep without its ERP correction,
// to 1 %: both lose the energy the velocity solve takes away as the bob
// drifts off its circle (-6.4e-4 over 10 s of `paper` at dt 1e-3). ODE's
// ERP pulls the bob back through its velocity and gives that energy back
// (erp 0.2: core's step's energy); Box2D's position solver moves the
// positions only, leaving the velocities, and halves the loss.
TEST(Box2dTest, NumericalDampingIsADriftCorrectedInPositionsOnly) {
  std::optional<EngineVariant> ode;
  for (const EngineVariant& ev : all_variants()) {
    if (ev.full_name() == "ode:step") ode = ev;
  }
  if (!ode) GTEST_SKIP() << "ODE is not compiled in";
  const Scenario s = scenario("paper");
  const auto energy_final = [&](const EngineVariant& ev, const EngineOptions& options) {
    RunSettings settings;
    settings.options = options;
    return run(ev, s, settings).energy.final_value;
  };
  const EngineVariant box2d = find_variant("box2d:step");
  const double box2d_uncorrected = energy_final(box2d, {{"position_iterations", "0"}});
  const double ode_uncorrected = energy_final(*ode, {{"erp", "0"}});
  const double box2d_corrected = energy_final(box2d, {});
  const double ode_corrected = energy_final(*ode, {});
  RecordProperty("box2d_no_position_solver", fmt::format("{:.4e}", box2d_uncorrected));
  RecordProperty("ode_erp_0", fmt::format("{:.4e}", ode_uncorrected));
  RecordProperty("box2d", fmt::format("{:.4e}", box2d_corrected));
  RecordProperty("ode", fmt::format("{:.4e}", ode_corrected));
  EXPECT_NEAR(box2d_uncorrected / ode_uncorrected, 1.0, 0.01);
  // The position solver halves the loss (measured 1.94 times less) and
  // leaves 3.5 times ODE's (core's step's own phase of its energy swing).
  EXPECT_LT(box2d_uncorrected, 1.5 * box2d_corrected);
  EXPECT_LT(box2d_corrected, 2.0 * ode_corrected);
}

// Box2D's recommended iterations (8 velocity, 3 position) are already
// converged on this model: the pendulum and the cart are each held by one
// joint to the static body, two islands of one joint each, whose blocks
// Box2D solves exactly in its first iteration; later ones change nothing.
TEST(Box2dTest, DefaultIterationsAreAlreadyConverged) {
  const Scenario s = scenario("paper");
  const auto step = build_or_fail("step", s, s.dt);
  const auto converged = build_or_fail("converged", s, s.dt);
  const auto one =
      build_or_fail("step", s, s.dt, {{"velocity_iterations", "1"}, {"position_iterations", "1"}});
  ASSERT_TRUE(step && converged && one);
  double worst = 0.0;
  double worst_one = 0.0;
  for (std::int64_t i = 0; i < s.steps(s.dt); ++i) {
    step->step();
    converged->step();
    one->step();
    worst = std::max(worst, testing::max_difference(step->state(), converged->state()));
    worst_one = std::max(worst_one, testing::max_difference(step->state(), one->state()));
  }
  RecordProperty("converged_minus_step", fmt::format("{:.3e}", worst));
  RecordProperty("one_iteration_minus_step", fmt::format("{:.3e}", worst_one));
  // 100 and 100 iterations step bit for bit as 8 and 3; one and one differ
  // by the float round-off of the second iteration's residual correction
  // (measured 1.25e-6 rad over 10 s), within the scheme tolerance.
  EXPECT_EQ(worst, 0.0);
  EXPECT_GT(worst_one, 0.0);
  EXPECT_LE(worst_one, scheme_tolerance());
}

// Trap (linear slop and Baumgarte, README): the position solver corrects
// each joint fully in its first iteration and stops when every joint's
// error is within b2_linearSlop (5 mm): on this model it never takes a
// second (1 and 3 position iterations give the same motion, above).
// b2_baumgarte acts on contacts only, and there are none. Without the
// position solver (0 iterations) the joints drift: the bob leaves its
// circle by far more than float's round-off.
TEST(Box2dTest, PositionSolverHoldsTheJointsToRoundOff) {
  const Scenario s = scenario("paper");
  RunSettings with;
  const RunResult corrected = run(find_variant("box2d:step"), s, with);
  RunSettings without;
  without.options = {{"position_iterations", "0"}};
  const RunResult drifting = run(find_variant("box2d:step"), s, without);
  ASSERT_TRUE(corrected.constraint_drift && drifting.constraint_drift);
  RecordProperty("pivot_drift", fmt::format("{:.3e}", corrected.constraint_drift->pivot));
  RecordProperty("pivot_drift_without_position_solver",
                 fmt::format("{:.3e}", drifting.constraint_drift->pivot));
  // Float's resolution at 0.4 m is 3e-8 m.
  EXPECT_LT(corrected.constraint_drift->pivot, 1e-7);
  EXPECT_GT(drifting.constraint_drift->pivot, 10 * corrected.constraint_drift->pivot);
  EXPECT_EQ(statistic(*build_or_fail("step", s, s.dt), "contacts"), 0.0);
}

// Trap (sleeping, README): with Box2D's default allowSleep a pendulum
// swinging at 5 mm/s at the bottom falls asleep (b2_timeToSleep 0.5 s) and
// stops; the adapter's bodies never sleep: a swing that slow still follows
// core's step.
TEST(Box2dTest, SleepingIsOff) {
  const double asleep = traps::seconds_until_asleep(true, 2.0);
  RecordProperty("asleep_after_s", fmt::format("{}", asleep));
  EXPECT_GT(asleep, 0.4);
  EXPECT_LT(traps::seconds_until_asleep(true, 2.0), 1.0);
  EXPECT_LT(traps::seconds_until_asleep(false, 2.0), 0.0);
  // theta0 0.01 deg, x0 0: bob and cart below 1 mm/s throughout.
  const Scenario s = scenario("paper", {{"theta0_deg", "0.01"}, {"x0", "0"}, {"duration", "3"}});
  const auto sim = build_or_fail("step", s, s.dt);
  ASSERT_TRUE(sim);
  const double worst = testing::max_theta_difference(*sim, s, semi_implicit_euler_step);
  RecordProperty("slow_swing_theta_difference", fmt::format("{:.3e}", worst));
  // Of the swing's 1.7e-4 rad amplitude.
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(std::abs(sim->state().thetadot()), 0.0);
}

// Trap (per-step limits, README): Box2D moves a body at most 2 m and turns
// it at most pi/2 in one step, silently. A step that reaches a limit is
// reported as divergence at that step, with the steps counted: a pendulum
// started at 1000 rad/s at dt 1e-2 (10 rad a step) at the first step, and
// `stiff` at dt 0.1 (unstable for every explicit scheme) once it has grown,
// rather than as a bounded run; the same pendulum at dt 1e-3 (1 rad a
// step) runs.
TEST(Box2dTest, PerStepLimitsAreReportedAsDivergence) {
  const traps::OneStep free = traps::one_step_of_a_free_body(3000.0, 3000.0, 1e-3);
  RecordProperty("free_body_translation", fmt::format("{}", free.translation));
  EXPECT_NEAR(free.translation, 2.0, 1e-6);                // 3 m asked
  EXPECT_NEAR(free.rotation, std::numbers::pi / 2, 1e-6);  // 3 rad asked

  const auto clipped_steps = [](const RunResult& r) {
    for (const auto& [key, value] : r.engine_statistics) {
      if (key == "clipped_steps") return value;
    }
    return std::nan("");
  };
  const Scenario spinning = scenario("paper", {{"thetadot0", "1000"}, {"duration", "1"}});
  RunSettings coarse;
  coarse.dt = 1e-2;
  const RunResult clipped = run(find_variant("box2d:step"), spinning, coarse);
  EXPECT_TRUE(clipped.diverged);
  EXPECT_EQ(clipped.steps, 1);
  EXPECT_EQ(clipped_steps(clipped), 1.0);
  RunSettings fine;
  fine.dt = 1e-3;
  const RunResult fine_run = run(find_variant("box2d:step"), spinning, fine);
  EXPECT_FALSE(fine_run.diverged);
  EXPECT_EQ(clipped_steps(fine_run), 0.0);

  RunSettings unstable;
  unstable.dt = 0.1;
  const RunResult r = run(find_variant("box2d:step"), scenario("stiff"), unstable);
  EXPECT_TRUE(r.diverged);
  EXPECT_GT(clipped_steps(r), 0.0);
}

// Trap (warm starting survives a reset, README): a Box2D world whose
// bodies are moved back to the start steps differently from a new one
// where its solver iterates (the joints' cached impulses; measured: not on
// this model's single joints, solved exactly, but on a chain of two); the
// adapter's reset, a new world, steps exactly like a new simulation.
TEST(Box2dTest, ResetSimulationStepsExactlyLikeANewOne) {
  const traps::ResetDifferences moved = traps::reset_by_moving_bodies_difference(500);
  RecordProperty("moved_back_pendulum_m", fmt::format("{:.3e}", moved.pendulum));
  RecordProperty("moved_back_chain_m", fmt::format("{:.3e}", moved.chain));
  EXPECT_GT(moved.chain, 0.0);
  const Scenario s = scenario("damped");
  const auto reused = build_or_fail("step", s, s.dt);
  const auto fresh = build_or_fail("step", s, s.dt);
  ASSERT_TRUE(reused && fresh);
  for (int i = 0; i < 700; ++i) reused->step();
  reused->set_state(s.initial_state());
  EXPECT_EQ(reused->time(), 0.0);
  for (int i = 0; i < 700; ++i) {
    reused->step();
    fresh->step();
    ASSERT_EQ(reused->state(), fresh->state()) << "step " << i;
  }
}

// Trap (zero inertia, docs/engine-traps.md): Box2D takes a zero
// rotational inertia as infinite, and a pendulum that cannot turn does not
// swing; the adapter refuses the point-mass bob before calling Box2D.
TEST(Box2dTest, RefusesTheZeroInertiaBobBecauseBox2dWouldHoldItStill) {
  EXPECT_LT(traps::zero_inertia_pendulum_swing(), 1e-6);
  const Scenario s = scenario("paper-point-mass");
  const BuildResult b = build("step", s, s.dt);
  EXPECT_FALSE(b.simulation);
  EXPECT_NE(b.refusal.find("bob_radius"), std::string::npos) << b.refusal;
  EXPECT_NE(b.refusal.find("cannot turn"), std::string::npos) << b.refusal;
}

// Trap (default gravity, docs/engine-traps.md): the scenario's g, not
// Box2D's (it has none of its own; the world's is set from the scenario).
TEST(Box2dTest, GravityIsTheScenarios) {
  const Scenario s = scenario("paper", {{"g", "1.62"}});
  const auto sim = build_or_fail("step", s, s.dt);
  ASSERT_TRUE(sim);
  EXPECT_LE(testing::max_theta_difference(*sim, s, semi_implicit_euler_step), scheme_tolerance());
}

// Trap (forces cleared by the step, README): one step from a moving state
// is one step of core's scheme, with both dampers acting: the forces of one
// step do not reach the next (to float's round-off of one step).
TEST(Box2dTest, OneStepIsOneStepOfCoresScheme) {
  const Scenario s = scenario("damped");
  const auto sim = build_or_fail("step", s, 1e-3);
  ASSERT_TRUE(sim);
  const double worst =
      testing::one_step_difference(*sim, s.parameters, 1e-3, 200, semi_implicit_euler_step);
  RecordProperty("one_step_difference", fmt::format("{:.3e}", worst));
  EXPECT_LT(worst, 1e-6);
  // Two half steps are another scheme, far from it.
  const PlanarState from{0.1, 0.02, 0.5, -0.3};
  const PlanarState one = semi_implicit_euler_step(s.parameters, from, 1e-3, 0.0);
  const PlanarState two = semi_implicit_euler_step(
      s.parameters, semi_implicit_euler_step(s.parameters, from, 5e-4, 0.0), 5e-4, 5e-4);
  EXPECT_GT(testing::max_difference(one, two), 10 * worst);
}

// The energy of `paper` over 10 s at dt 1e-3 swings as core's semi-implicit
// Euler's does (its own oscillation of (omega h)-order) and does not drift
// beyond float's round-off from it.
TEST(Box2dTest, EnergyBehavesAsCoresSemiImplicitEuler) {
  const Scenario s = scenario("paper");
  const RunResult r = run(find_variant("box2d:step"), s, {});
  Trajectory core;
  PlanarState q = s.initial_state();
  for (std::int64_t i = 0; i <= s.steps(s.dt); ++i) {
    core.t.push_back(static_cast<double>(i) * s.dt);
    core.q.push_back(q);
    q = semi_implicit_euler_step(s.parameters, q, s.dt, 0.0);
  }
  const EnergyDrift mine = energy_drift(s.parameters, r.trajectory);
  const EnergyDrift theirs = energy_drift(s.parameters, core);
  RecordProperty("energy_max_abs", fmt::format("{:.4e}", mine.max_abs));
  RecordProperty("core_energy_max_abs", fmt::format("{:.4e}", theirs.max_abs));
  RecordProperty("energy_final", fmt::format("{:.4e}", mine.final_value));
  RecordProperty("core_energy_final", fmt::format("{:.4e}", theirs.final_value));
  EXPECT_NEAR(mine.max_abs, theirs.max_abs, 0.1 * theirs.max_abs);
}

// The adapter's step adds no heap allocation of its own (Box2D allocates
// with malloc, from its own block and stack allocators, not counted here).
TEST(Box2dTest, StepAllocatesNothingOfTheAdapters) {
  const Scenario s = scenario("forced");
  const auto sim = build_or_fail("step", s, s.dt);
  ASSERT_TRUE(sim);
  sim->step();
  const long before = testing::allocations();
  for (int i = 0; i < 1000; ++i) sim->step();
  EXPECT_EQ(testing::allocations() - before, 0);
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
TEST(Box2dTest, RefusesTheBallJointAsA2dEngine) {
  Scenario s = find_scenario("paper");
  s.parameters.joint = Joint::kBall;
  s.initial.phi0_deg = 3.0;
  const EngineVariant any = all_of("box2d");
  ASSERT_TRUE(any.engine);
  for (const Variant& v : any.engine->variants) {
    const BuildResult b = any.engine->build(s, v, s.dt, {});
    EXPECT_FALSE(b.simulation) << v.name;
    EXPECT_NE(b.refusal.find("Box2D is a 2D engine"), std::string::npos) << b.refusal;
    EXPECT_NE(b.refusal.find("ball joint"), std::string::npos) << b.refusal;
    EXPECT_EQ(b.refusal.find('\n'), std::string::npos) << b.refusal;
    EXPECT_THROW(run(EngineVariant{any.engine, &v}, s, {}), RefusedError);
  }
}

}  // namespace
}  // namespace modalbench
