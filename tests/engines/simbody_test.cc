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

}  // namespace
}  // namespace modalbench
