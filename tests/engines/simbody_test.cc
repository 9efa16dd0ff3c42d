// Tests where Simbody differs from the other engines: the first stepTo()
// that takes no step, its clock, the accuracy-controlled variant's own step
// counts, which of its integrators conserve energy, and what each integrator
// does with the damping and the forcing.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "bench/run/run.h"
#include "core/integrators.h"
#include "engines/registry.h"
#include "engines/simbody/simbody_model.h"
#include "tests/engines/ball_joint_checks.h"
#include "tests/support.h"

namespace modalbench {
namespace {

std::unique_ptr<Simulation> build(const std::string& variant, const Scenario& s, double dt) {
  const EngineVariant ev = find_variant("simbody:" + variant);
  BuildResult b = ev.engine->build(s, *ev.variant, dt, {});
  EXPECT_TRUE(b.simulation) << b.refusal;
  return std::move(b.simulation);
}

double statistic(const RunResult& r, const std::string& name) {
  for (const auto& [key, value] : r.engine_statistics) {
    if (key == name) return value;
  }
  ADD_FAILURE() << "no statistic " << name;
  return 0.0;
}

// The first stepTo() after initialize() returns without a step; the adapter
// takes it in set_state, so that each step() is exactly one step, also after
// a reset.
TEST(SimbodyTest, EveryStepAdvancesByExactlyOneStep) {
  const auto sim = build("rkm", find_scenario("paper"), 1e-3);
  ASSERT_TRUE(sim);
  for (int reset = 0; reset < 2; ++reset) {
    sim->set_state({0.1, 0.0, 0.0, 0.0});
    EXPECT_EQ(sim->time(), 0.0);
    for (int i = 1; i <= 5; ++i) {
      sim->step();
      EXPECT_NEAR(sim->time(), i * 1e-3, 1e-15) << "step " << i;
    }
  }
}

// Simbody adds up its time at a fixed step: after 1e4 steps it is a little
// off i * dt, far less than anything the metrics could notice.
TEST(SimbodyTest, ClockStaysWithinRoundOffOfStepsTimesDt) {
  const RunResult r = run(find_variant("simbody:semi-explicit-euler"), find_scenario("paper"), {});
  EXPECT_EQ(r.steps, 10000);
  EXPECT_NEAR(r.trajectory.t.back(), 10.0, 1e-10);
}

// Under accuracy control Simbody takes its own, longer steps and reports at
// every dt: the statistics say how many.
TEST(SimbodyTest, AdaptiveVariantTakesItsOwnSteps) {
  const RunResult r = run(find_variant("simbody:rkm-adaptive"), find_scenario("paper"), {});
  const double steps = statistic(r, "integrator_steps");
  EXPECT_GT(steps, 10.0);
  EXPECT_LT(steps, 0.2 * static_cast<double>(r.steps));  // measured: 454 for 10000 reports
  EXPECT_GT(statistic(r, "realizations"), steps);
  EXPECT_LT(r.vs_nonlinear.rms_normalized[0], 1e-5);
}

// Which integrator a variant names: explicit Euler gains energy at every
// step, the symplectic ones keep it bounded.
TEST(SimbodyTest, ExplicitEulerGainsEnergyWhereSymplecticSchemesDoNot) {
  const Scenario s = find_scenario("paper");
  const RunResult explicit_euler = run(find_variant("simbody:explicit-euler"), s, {});
  const RunResult semi = run(find_variant("simbody:semi-explicit-euler"), s, {});
  const RunResult verlet = run(find_variant("simbody:verlet"), s, {});
  // 2 sigma T with sigma = omega^2 dt / 2 per mode: about 0.1 for mode 2.
  EXPECT_GT(explicit_euler.energy.final_value, 0.05);
  EXPECT_LT(std::abs(semi.energy.final_value), 5e-3);
  EXPECT_LT(std::abs(verlet.energy.final_value), 1e-5);
  EXPECT_GT(explicit_euler.measured.growth_rate(1), 0.01);  // theory: 0.018 1/s
  EXPECT_LT(std::abs(semi.measured.growth_rate(1)), 1e-4);
}

TEST(SimbodyTest, BuildsTheZeroInertiaBob) {
  const auto sim = build("rkm", find_scenario("paper-point-mass"), 1e-3);
  EXPECT_TRUE(sim);
}

// ---------------------------------------------------------------------------
// Damping and forcing
// ---------------------------------------------------------------------------

Scenario scenario(const std::string& name, std::initializer_list<Override> overrides = {}) {
  return find_scenario(name, std::span<const Override>(overrides.begin(), overrides.size()));
}

// `forced` with a torque on the pendulum as well, at a step large enough
// (1e-2 s) that the schemes differ far above round-off.
Scenario forced_both_ways() { return scenario("forced", {{"T0", "0.3"}, {"dt", "0.01"}}); }

// Two semi-implicit Euler half steps with the damping explicit:
// Simbody's semi-explicit Euler 2 (its step-doubling estimate keeps the two
// half steps and does not extrapolate).
PlanarState two_half_steps(const Parameters& p, const PlanarState& s, double dt, double t) {
  return semi_implicit_euler_step(p, semi_implicit_euler_step(p, s, 0.5 * dt, t), 0.5 * dt,
                                  t + 0.5 * dt);
}

// Simbody's first-order integrators evaluate the damper and the forcing at
// the state the step starts from: semi-explicit Euler is core's semi-implicit
// Euler with the damping explicit (the force of the starting velocities);
// semi-explicit Euler 2 is two such half steps; explicit Euler is forward
// Euler. Five steps of 1e-2 s from a moving state with both dampers and both
// forcings, each against the core scheme from the engine's own state.
TEST(SimbodyTest, FirstOrderIntegratorsTakeTheDampingOfTheStartingVelocities) {
  const Scenario s = forced_both_ways();
  const Parameters& p = s.parameters;
  const auto semi = build("semi-explicit-euler", s, s.dt);
  const auto semi2 = build("semi-explicit-euler2", s, s.dt);
  const auto forward = build("explicit-euler", s, s.dt);
  ASSERT_TRUE(semi && semi2 && forward);
  const double semi_explicit =
      testing::one_step_difference(*semi, p, s.dt, 5, semi_implicit_euler_step);
  const double semi_implicit =
      testing::one_step_difference(*semi, p, s.dt, 5, semi_implicit_euler_implicit_damping_step);
  const double semi2_halves = testing::one_step_difference(*semi2, p, s.dt, 5, two_half_steps);
  const double semi2_whole =
      testing::one_step_difference(*semi2, p, s.dt, 5, semi_implicit_euler_step);
  const double forward_euler =
      testing::one_step_difference(*forward, p, s.dt, 5, explicit_euler_step);
  const double forward_semi =
      testing::one_step_difference(*forward, p, s.dt, 5, semi_implicit_euler_step);
  EXPECT_LT(semi_explicit, 1e-14);  // measured: 1.4e-17
  EXPECT_GT(semi_implicit, 1e-6);   // measured: 5.2e-5
  EXPECT_LT(semi2_halves, 1e-14);   // measured: 5.6e-17
  EXPECT_GT(semi2_whole, 1e-6);     // measured: 5.4e-4
  EXPECT_LT(forward_euler, 1e-14);  // measured: 5.6e-17
  EXPECT_GT(forward_semi, 1e-6);    // measured: 3.4e-4
  EXPECT_EQ(find_variant("simbody:semi-explicit-euler").variant->damping, DampingScheme::kExplicit);
}

// Over `damped` and `forced` (shortened to 5 s), semi-explicit Euler 2 and
// explicit Euler follow their own schemes (two half steps of semi-implicit
// Euler, forward Euler) within semi-explicit Euler's scheme tolerance.
// Measured: 5.2e-14 and 5.6e-14 rad on `damped`, 6.5e-14 and 6.6e-14 on
// `forced` (Simbody's own arithmetic). Semi-explicit Euler itself is a
// kSemiImplicitEuler variant: the conformance suite checks its explicit
// damping over both scenarios (SemiImplicitEulerVariantsTreatDampingAsDeclared,
// ...TakeTheForcingAtTheStepsStart), and the orders of the Runge-Kutta
// integrators and Verlet on `forced` (ForcedErrorShrinksAtTheVariantsOrder).
TEST(SimbodyTest, FirstOrderIntegratorsFollowTheirSchemesOnDampedAndForced) {
  const double tolerance =
      find_variant("simbody:semi-explicit-euler").variant->checks.scheme_tolerance;
  for (const char* name : {"damped", "forced"}) {
    const Scenario s = scenario(name, {{"duration", "5"}});
    const auto semi2 = build("semi-explicit-euler2", s, s.dt);
    const auto forward = build("explicit-euler", s, s.dt);
    ASSERT_TRUE(semi2 && forward);
    EXPECT_LT(testing::max_theta_difference(*semi2, s, two_half_steps), tolerance) << name;
    EXPECT_LT(testing::max_theta_difference(*forward, s, explicit_euler_step), tolerance) << name;
  }
}

// The times the forcing is evaluated at in the second fixed step of h from
// t = 0 (from h to 2 h), in units of h: every Runge-Kutta integrator
// evaluates the forces at the step's start (the accepted state of the step
// before) and then at each of its stages' own times.
TEST(SimbodyTest, ForcingIsEvaluatedAtEachStagesTime) {
  const Parameters p = forced_both_ways().parameters;
  const engines::simbody::ModelParameters mp{
      p.m1, p.m2, p.k, p.L, p.a, p.g, bob_inertia_cm(p), p.c_theta, p.c_x, p.T0, p.F0, p.Omega};
  using engines::simbody::Method;
  const double h = 0.01;
  struct Expected {
    Method method;
    std::vector<double> stages;  // c_i of the stages after the first
  };
  const Expected cases[] = {
      {Method::kMerson, {1.0 / 3, 1.0 / 3, 0.5, 1.0}},
      {Method::kFeldberg, {0.25, 0.375, 12.0 / 13, 1.0, 0.5}},
      {Method::kRk3, {0.5, 1.0}},
      {Method::kRk2, {1.0}},
  };
  for (const Expected& e : cases) {
    engines::simbody::Model model(mp, e.method, h);
    model.set_state({0.1, 0.02, 0.5, -0.3});
    model.step();
    std::vector<double> times;
    model.record_forcing_times(&times);
    model.step();
    model.record_forcing_times(nullptr);
    std::vector<double> expected = {1.0};
    for (const double c : e.stages) expected.push_back(1.0 + c);
    ASSERT_EQ(times.size(), expected.size())
        << static_cast<int>(e.method) << ": " << ::testing::PrintToString(times);
    for (std::size_t i = 0; i < times.size(); ++i) {
      EXPECT_NEAR(times[i] / h, expected[i], 1e-12) << static_cast<int>(e.method) << " " << i;
    }
  }
  // Verlet: its functional iteration of the implicit trapezoid rule, all at
  // the step's end.
  engines::simbody::Model verlet(mp, Method::kVerlet, h);
  verlet.set_state({0.1, 0.02, 0.5, -0.3});
  std::vector<double> times;
  verlet.record_forcing_times(&times);
  verlet.step();
  verlet.record_forcing_times(nullptr);
  ASSERT_FALSE(times.empty());
  for (const double t : times) EXPECT_NEAR(t, h, 1e-15);
}

}  // namespace
}  // namespace modalbench

namespace modalbench {
namespace {

// The dynamics evaluations are Simbody's realisations through Acceleration
// since set_state(): at a fixed step, the scheme's stages (Merson 5,
// Feldberg 6, RK3 3, RK2 2, semi-explicit Euler 1, its step-doubling
// variant 2: the full step and the first half step share the start, the
// second half step needs the midpoint; Verlet 2: its functional iteration
// at the step's end; explicit Euler 1). Each step evaluates its starting
// state when it begins (the end of the step before, ForcingIsEvaluatedAt-
// EachStagesTime): the first step's start was set_state()'s, so the
// Runge-Kutta schemes and semi-explicit Euler count one fewer over a run.
TEST(SimbodyTest, DynamicsEvaluationsAreTheSchemesStages) {
  const std::pair<const char*, double> cases[] = {{"rkm", 5},
                                                  {"rkf", 6},
                                                  {"rk3", 3},
                                                  {"rk2", 2},
                                                  {"semi-explicit-euler", 1},
                                                  {"semi-explicit-euler2", 2},
                                                  {"verlet", 2},
                                                  {"explicit-euler", 1}};
  constexpr int kSteps = 400;
  for (const char* name : {"paper", "damped"}) {
    for (const auto& [variant, per_step] : cases) {
      const auto sim = build(variant, find_scenario(name), 1e-3);
      ASSERT_TRUE(sim);
      for (int i = 0; i < kSteps; ++i) sim->step();
      EXPECT_NEAR(testing::statistic(*sim, "dynamics_evaluations"), kSteps * per_step, 1.0)
          << variant << " on " << name;
    }
  }
}

// Verlet's functional iteration at the step's end is iterated to Simbody's
// convergence test: 2 evaluations per step at dt 1e-3 on `paper`, more at a
// coarser step, where the iteration converges more slowly (measured over the
// sweep's 10 s: 3.00 at dt 1e-2, 2.81 at 3e-3, 2.00 at 1e-3 and below).
TEST(SimbodyTest, VerletIteratesMoreAtACoarserStep) {
  const Scenario s = find_scenario("paper");
  auto per_step = [&](double dt) {
    const auto sim = build("verlet", s, dt);
    for (int i = 0; i < 500; ++i) sim->step();
    return testing::statistic(*sim, "dynamics_evaluations") / 500;
  };
  EXPECT_DOUBLE_EQ(per_step(1e-3), 2.0);
  EXPECT_GT(per_step(1e-2), 2.5);
}

// What is counted is what the forces see: on a forced system, every
// realisation evaluates the forcing once (the forcing element records the
// time of every evaluation), so over any run of steps the two counts agree.
TEST(SimbodyTest, DynamicsEvaluationsAreTheForceEvaluations) {
  const Parameters p = scenario("forced", {{"T0", "0.3"}}).parameters;
  const engines::simbody::ModelParameters mp{
      p.m1, p.m2, p.k, p.L, p.a, p.g, bob_inertia_cm(p), p.c_theta, p.c_x, p.T0, p.F0, p.Omega};
  using engines::simbody::Method;
  for (const Method m : {Method::kMerson, Method::kFeldberg, Method::kRk3, Method::kRk2,
                         Method::kSemiExplicitEuler, Method::kSemiExplicitEuler2, Method::kVerlet,
                         Method::kExplicitEuler, Method::kMersonAdaptive}) {
    engines::simbody::Model model(mp, m, 1e-3);
    model.set_state({0.1, 0.02, 0.5, -0.3});
    auto evaluations = [&] {
      for (const auto& [key, value] : model.statistics()) {
        if (key == "dynamics_evaluations") return value;
      }
      return -1.0;
    };
    model.step();
    const double before = evaluations();
    std::vector<double> times;
    model.record_forcing_times(&times);
    for (int i = 0; i < 100; ++i) model.step();
    model.record_forcing_times(nullptr);
    EXPECT_EQ(evaluations() - before, static_cast<double>(times.size())) << static_cast<int>(m);
  }
}

// ---------------------------------------------------------------------------
// The ball joint (the spherical system, Joint::kBall): a MobilizedBody::Ball,
// a unit quaternion in q (normalised by the integrators after each step)
// and the angular velocity in u.
// ---------------------------------------------------------------------------

namespace ball = testing::ball;

// What each variant measured at dt 1e-3 (10 s): the ball run from a
// planar start against the hinge run (theta, rad), and the largest |spin|
// (rad/s) on spherical-large; the bounds are about twice these.
struct BallExpectation {
  const char* variant;
  double planar_start;  ///< measured ball - hinge, rad
  double spin_large;    ///< measured largest |spin| on spherical-large, rad/s
  double order_ratio;   ///< error ratio per halving of dt (2^order), 0: not tested
  double big_dt;        ///< the largest of the three steps of the order test
};

constexpr BallExpectation kBall[] = {
    {"simbody:rkm", 5.4e-15, 1.1e-11, 16.0, 1e-2},
    {"simbody:rkf", 3.5e-15, 8.2e-12, 16.0, 1e-2},
    {"simbody:rk3", 1.2e-11, 1.0e-7, 8.0, 1e-2},
    {"simbody:rk2", 4.2e-9, 3.1e-7, 4.0, 4e-3},
    {"simbody:semi-explicit-euler", 8.4e-9, 1.8e-12, 2.0, 2e-3},
    {"simbody:semi-explicit-euler2", 2.1e-9, 7.8e-13, 2.0, 2e-3},
    {"simbody:verlet", 4.2e-9, 7.5e-13, 4.0, 4e-3},
    {"simbody:explicit-euler", 1.1e-8, 4.2e-2, 2.0, 2e-3},
    // Under accuracy control: its steps are its own, and its error is its
    // tolerance's, not dt's (1.23e-6 at 2 s whatever dt).
    {"simbody:rkm-adaptive", 5.1e-7, 1.8e-7, 0.0, 0.0},
};

TEST(SimbodyBallTest, StateReadsBack) {
  const State pose{0.4, -0.3, 0.03, -0.8, 0.5, 0.2};
  for (const BallExpectation& e : kBall) {
    const auto sim = ball::build(e.variant, ball::spherical(), 1e-3);
    ASSERT_TRUE(sim);
    EXPECT_EQ(sim->state().dof(), 3u);
    sim->set_state(pose);
    const State back = sim->state();
    for (std::size_t i = 0; i < 6; ++i)
      EXPECT_NEAR(back[i], pose[i], 1e-14) << e.variant << " " << i;
    EXPECT_LT(std::abs(sim->spin()), 1e-15) << e.variant;
  }
}

// Trap (the quaternion's step is not the hinge's, README): from a planar
// start the Ball turns about the Pin's axis alone, yet only the fourth-order
// variants give the Pin's run to round-off. Simbody integrates the
// quaternion as four numbers, qdot = q omega / 2, and normalises it after
// the step: for semi-explicit Euler that turns by 2 atan(h omega / 2), not
// h omega, a third-order difference per step, 8.4e-9 rad over 10 s; the
// other variants' differences are their local errors in q.
TEST(SimbodyBallTest, PlanarStartIsTheHingeRunToTheQuaternionsStep) {
  for (const BallExpectation& e : kBall) {
    const ball::PlanarStartDifference d = ball::ball_vs_hinge(e.variant);
    EXPECT_LT(d.theta, 2.0 * e.planar_start + 1e-14) << e.variant;
    EXPECT_EQ(d.phi, 0.0) << e.variant;
  }
  // The semi-explicit Euler's difference is the quaternion's step and not
  // round-off: it is there.
  EXPECT_GT(ball::ball_vs_hinge("simbody:semi-explicit-euler").theta, 4e-9);
}

// The quaternion is smooth in time, so every fixed-step variant keeps its
// order on the ball (error at 2 s on spherical, each step half the last:
// rkm 16.0, 16.0; rkf 15.3, 15.7; rk3 8.3, 8.2; rk2 4.0, 4.0; verlet 4.0,
// 4.0; the Eulers 2.0, 2.0; explicit Euler 2.06, 2.03).
TEST(SimbodyBallTest, ConvergesAtItsOrder) {
  for (const BallExpectation& e : kBall) {
    if (e.order_ratio == 0.0) continue;
    const std::vector<double> errors =
        ball::errors_at(e.variant, ball::spherical(), {e.big_dt, e.big_dt / 2, e.big_dt / 4}, 2.0);
    ASSERT_EQ(errors.size(), 3u);
    EXPECT_NEAR(errors[1] / errors[2], e.order_ratio, 0.1 * e.order_ratio) << e.variant;
  }
}

// The spin: the symplectic variants (the semi-explicit Eulers, Verlet) keep
// it to round-off (below 2e-12 rad/s), the Runge-Kutta ones to their local
// error (rk3 1.0e-7, rk2 3.1e-7 rad/s on spherical-large), and explicit Euler
// lets it grow to 4.2e-2 rad/s: its new rotation is the old velocity's
// while its new angular velocity has moved on, so omega . u drifts.
TEST(SimbodyBallTest, SpinStaysZeroToTheSchemesError) {
  for (const BallExpectation& e : kBall) {
    const double spin = ball::max_spin(e.variant, ball::spherical_large());
    EXPECT_LT(spin, 2.0 * e.spin_large) << e.variant;
  }
}

// The period of phi from a phi-only start of 3 deg against its exact
// 1.269124 s: rkm 2e-12, rkf 4e-13, rk3 -1.1e-10, rk2 -4.1e-6, the
// symplectic first- and second-order variants the symplectic phase error
// -omega_phi^2 dt^2 / 24 (-1.02e-6; the step-doubled Euler a quarter),
// rkm-adaptive 6.6e-7 (its tolerance). Explicit Euler's (+6.0e-5) is left
// out: its amplitude grows.
TEST(SimbodyBallTest, OutOfPlanePeriod) {
  const double w = ball::omega_phi(ball::spherical().parameters);
  const double symplectic = -w * w * 1e-6 / 24.0;
  EXPECT_LT(std::abs(ball::phi_period_error("simbody:rkm")), 1e-10);
  EXPECT_LT(std::abs(ball::phi_period_error("simbody:rkf")), 1e-10);
  EXPECT_LT(std::abs(ball::phi_period_error("simbody:rk3")), 1e-9);
  EXPECT_NEAR(ball::phi_period_error("simbody:semi-explicit-euler"), symplectic, 2e-8);
  EXPECT_NEAR(ball::phi_period_error("simbody:semi-explicit-euler2"), symplectic / 4, 1e-8);
  EXPECT_NEAR(ball::phi_period_error("simbody:verlet"), symplectic, 2e-8);
  EXPECT_LT(std::abs(ball::phi_period_error("simbody:rk2")), 1e-5);
  EXPECT_LT(std::abs(ball::phi_period_error("simbody:rkm-adaptive")), 2e-6);
}

// Semi-explicit Euler is core's semi-implicit Euler on the Pin; on the Ball
// it is not core's general semi_implicit_euler_step in (theta, phi): it
// steps the angular velocity, then the quaternion by it. 8.4e-9 rad from it
// on the planar start (the quaternion's step), 6.7e-6 on spherical and
// 3.0e-3 on spherical-large, against 1.1e-4 rad rms from the reference.
TEST(SimbodyBallTest, SemiExplicitEulerIsNotCoreSieInThetaPhi) {
  EXPECT_LT(
      ball::difference_from_core_sie("simbody:semi-explicit-euler", ball::spherical(5.0, 0.0)),
      2e-8);
  const double apart =
      ball::difference_from_core_sie("simbody:semi-explicit-euler", ball::spherical());
  EXPECT_GT(apart, 3e-6);
  EXPECT_LT(apart, 1e-5);
}

// The Ball's Euler-angle form (ModelParameters::euler_angles: Simbody's
// setUseEulerAngles, body-fixed 1-2-3 angles in q, the angular velocity
// still in u, so that the damper is unchanged) integrates the same system
// in other coordinates. Chosen over a Gimbal, whose u are the angles' rates
// (a MobilityLinearDamper on them would not damp the angular velocity).
// With rkm the two runs agree to 2.9e-15 rad over 10 s at dt 1e-3 (3.2e-11
// at 1e-2: fourth order). Trap (Euler angles lose the spin, README): with
// semi-explicit Euler the angles step by N(q) times the new angular
// velocity, not a turn about it, so the spin is no longer kept: 5.5e-7
// rad/s against the quaternion's 1.6e-14, and 3.7e-6 rad between the runs.
TEST(SimbodyBallTest, EulerAngleForm) {
  const Scenario s = ball::spherical();
  const Parameters& p = s.parameters;
  struct Pair {
    double apart = 0.0;
    double spin_euler = 0.0;
    double spin_quaternion = 0.0;
  };
  const auto compare = [&](engines::simbody::Method method) {
    const auto model = [&](bool euler) {
      engines::simbody::ModelParameters mp{p.m1, p.m2, p.k, p.L, p.a, p.g, bob_inertia_cm(p)};
      mp.ball = true;
      mp.euler_angles = euler;
      return std::make_unique<engines::simbody::Model>(mp, method, 1e-3);
    };
    const auto quaternion = model(false);
    const auto euler = model(true);
    const State q0 = s.initial_state();
    const engines::simbody::ModelState start{.theta = q0.q(0),
                                             .x = q0.q(2),
                                             .thetadot = q0.qdot(0),
                                             .xdot = q0.qdot(2),
                                             .phi = q0.q(1),
                                             .phidot = q0.qdot(1)};
    quaternion->set_state(start);
    euler->set_state(start);
    Pair r;
    for (int i = 0; i < 10000; ++i) {
      quaternion->step();
      euler->step();
      const engines::simbody::ModelState a = quaternion->state();
      const engines::simbody::ModelState b = euler->state();
      r.apart = std::max({r.apart, std::abs(a.theta - b.theta), std::abs(a.phi - b.phi)});
      r.spin_euler = std::max(r.spin_euler, std::abs(euler->spin()));
      r.spin_quaternion = std::max(r.spin_quaternion, std::abs(quaternion->spin()));
    }
    return r;
  };
  const Pair rkm = compare(engines::simbody::Method::kMerson);
  EXPECT_LT(rkm.apart, 1e-13);
  EXPECT_LT(rkm.spin_euler, 1e-12);
  const Pair see = compare(engines::simbody::Method::kSemiExplicitEuler);
  EXPECT_GT(see.spin_euler, 1e-7);
  EXPECT_LT(see.spin_euler, 2e-6);
  EXPECT_LT(see.spin_quaternion, 1e-13);
  EXPECT_GT(see.apart, 1e-6);
  EXPECT_LT(see.apart, 1e-5);
}

// F0 on the cart (2 N at 5 rad/s), from the state's time at every stage,
// as on the Pin: rkm 2.4e-12 rad rms in theta, semi-explicit Euler 1.1e-4.
TEST(SimbodyBallTest, ForcingOnTheCart) {
  const ball::RunSummary rkm = ball::run_summary("simbody:rkm", ball::spherical_forced());
  const ball::RunSummary see =
      ball::run_summary("simbody:semi-explicit-euler", ball::spherical_forced());
  EXPECT_LT(std::max(rkm.rms_theta, rkm.rms_phi), 5e-12);
  EXPECT_LT(std::max(see.rms_theta, see.rms_phi), 2.2e-4);
}

TEST(SimbodyBallTest, RefusesT0AndAPointMass) {
  const EngineVariant ev = find_variant("simbody:rkm");
  Scenario forced = ball::spherical();
  forced.parameters.T0 = 0.1;
  forced.parameters.Omega = 5.0;
  BuildResult b = ev.engine->build(forced, *ev.variant, forced.dt, {});
  EXPECT_FALSE(b.simulation);
  EXPECT_NE(b.refusal.find("spin about the rod"), std::string::npos) << b.refusal;
  Scenario point = ball::spherical();
  point.parameters.bob_radius = 0.0;
  b = ev.engine->build(point, *ev.variant, point.dt, {});
  EXPECT_FALSE(b.simulation);
  EXPECT_NE(b.refusal.find("Ball"), std::string::npos) << b.refusal;
}

// Every variant at dt 1e-3 against core's equations under RK4 at 1e-5 on
// spherical, spherical-large and spherical-damped (printed; the bounds are
// about twice the measured: rkm rms theta 1.9e-12 rad on spherical, 1.6e-11
// on spherical-large).
TEST(SimbodyBallTest, RunsTheSphericalScenarios) {
  struct Expected {
    const char* variant;
    double rms_spherical, rms_large, rms_damped;
  };
  for (const Expected& e : {Expected{"simbody:rkm", 4e-12, 3.2e-11, 2.7e-12},
                            Expected{"simbody:rkf", 4e-12, 3e-11, 2.4e-12},
                            Expected{"simbody:rk3", 2e-8, 1.8e-7, 1.4e-8},
                            Expected{"simbody:rk2", 1.4e-5, 1.1e-4, 9e-6},
                            Expected{"simbody:semi-explicit-euler", 2.2e-4, 1.7e-3, 1.8e-4},
                            Expected{"simbody:semi-explicit-euler2", 1.1e-4, 8.2e-4, 8.7e-5},
                            Expected{"simbody:verlet", 3.3e-6, 3e-5, 2.3e-6},
                            Expected{"simbody:explicit-euler", 7.4e-3, 6.2e-2, 5.1e-3},
                            Expected{"simbody:rkm-adaptive", 1.1e-6, 4e-7, 6e-10}}) {
    const ball::RunSummary small = ball::run_summary(e.variant, ball::spherical());
    const ball::RunSummary large = ball::run_summary(e.variant, ball::spherical_large());
    const ball::RunSummary damped = ball::run_summary(e.variant, ball::spherical_damped());
    EXPECT_LT(std::max(small.rms_theta, small.rms_phi), e.rms_spherical) << e.variant;
    EXPECT_LT(std::max(large.rms_theta, large.rms_phi), e.rms_large) << e.variant;
    EXPECT_LT(std::max(damped.rms_theta, damped.rms_phi), e.rms_damped) << e.variant;
  }
}

}  // namespace
}  // namespace modalbench
