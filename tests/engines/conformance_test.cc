// The conformance suite: every registered engine variant, with no test
// written for it, must build the scenario as docs/model.md specifies (or refuse
// it), follow the sign convention, converge to the nonlinear reference at its
// order, measure the right frequencies, and be deterministic. Tests ask a
// variant what it is (its order, its scheme), never its name. This file holds
// what every variant must do; the first-order schemes and the damping and
// forcing are in conformance_schemes_test.cc and conformance_damping_test.cc.
#include <cctype>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <string>
#include <thread>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "bench/run/run.h"
#include "engines/registry.h"
#include "tests/engines/conformance.h"
#include "tests/engines/precision.h"
#include "tests/support.h"

namespace modalbench::conformance {
namespace {

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ConformanceTest);

TEST_P(ConformanceTest, InitialStateReadsBack) {
  const EngineVariant& ev = GetParam();
  const Scenario s = scenario("paper", {{"thetadot0", "0.3"}, {"xdot0", "-0.1"}});
  const auto sim = build_or_fail(ev, s, s.dt);
  ASSERT_TRUE(sim);
  const PlanarState s0 = s.initial_state();
  const PlanarState q = sim->state();
  // Engines in maximal coordinates read theta back through trigonometry; an
  // engine in float stores the state in float, and steps by float(dt).
  const Precision precision = ev.variant->precision;
  EXPECT_NEAR(q.theta, s0.theta, testing::in_precision(1e-14, precision));
  EXPECT_NEAR(q.x, s0.x, testing::in_precision(1e-14, precision));
  EXPECT_NEAR(q.thetadot, s0.thetadot, testing::in_precision(1e-13, precision));
  EXPECT_NEAR(q.xdot, s0.xdot, testing::in_precision(1e-13, precision));
  EXPECT_EQ(sim->time(), 0.0);
  sim->step();
  EXPECT_NEAR(sim->time(), s.dt, testing::in_precision(1e-15, precision));
}

// docs/model.md: positive theta swings the bob towards +x, so from
// theta0 = 5 deg with the cart at x = 0 the spring pulls the cart towards +x.
// (Where the spring acts as generalised forces in joint coordinates, a
// reversed hinge axis moves (theta, x) the same way: there the adapter's
// build-time geometry check is what shows the sign; see
// docs/adding-an-engine.md, Sign.)
TEST_P(ConformanceTest, CartFirstMovesTowardsPlusX) {
  const EngineVariant& ev = GetParam();
  const Scenario s = scenario("paper", {{"x0", "0"}});
  const auto sim = build_or_fail(ev, s, 1e-3);
  ASSERT_TRUE(sim);
  for (int i = 0; i < 50; ++i) sim->step();
  const PlanarState q = sim->state();
  EXPECT_GT(q.x, 0.0);
  EXPECT_GT(q.xdot, 0.0);
  EXPECT_LT(q.theta, 5 * std::numbers::pi / 180.0);  // the bob swings back
}

// The observed order, log2 of the error ratio when dt halves, over 2 s of
// `paper` at dt 4e-3, 2e-3 and 1e-3. A variant under accuracy control
// instead keeps its error whatever the interval at which it reports. An
// unconverged iterative solver adds an error of its own that partly cancels
// the integrator's at coarse steps (ODE's QuickStep at 20 iterations: 1.65
// on this ladder): it is measured one octave finer, at 1e-3, 5e-4 and
// 2.5e-4, where QuickStep gives 0.81, with a wider tolerance.
TEST_P(ConformanceTest, ErrorShrinksAtTheVariantsOrder) {
  const EngineVariant& ev = GetParam();
  MODALBENCH_SKIP_IF_DEVIATES(ev);
  const Scenario s = scenario("paper", {{"duration", "2"}});
  const bool unconverged = ev.variant->unconverged_solver;
  const double coarsest = unconverged ? 1e-3 : 4e-3;
  const double e1 = rms_theta_error(ev, s, coarsest);
  const double e2 = rms_theta_error(ev, s, coarsest / 2);
  const double e3 = rms_theta_error(ev, s, coarsest / 4);
  if (ev.variant->accuracy > 0.0) {
    EXPECT_NEAR(e1 / e3, 1.0, 0.1) << ev.full_name() << ": errors " << e1 << ", " << e3;
    return;
  }
  const double order = 0.5 * (std::log2(e1 / e2) + std::log2(e2 / e3));
  RecordProperty("observed_order", fmt::format("{:.4f}", order));
  EXPECT_NEAR(order, ev.variant->order, unconverged ? 0.35 : 0.25)
      << ev.full_name() << ": errors " << e1 << ", " << e2 << ", " << e3;
}

// At dt 1e-4 the trajectory follows the nonlinear reference closely.
TEST_P(ConformanceTest, FineStepFollowsTheNonlinearReference) {
  const EngineVariant& ev = GetParam();
  MODALBENCH_SKIP_IF_DEVIATES(ev);
  const Scenario s = scenario("paper", {{"duration", "2"}});
  RunSettings settings;
  settings.dt = 1e-4;
  const RunResult r = run(ev, s, settings);
  const double bound = error_bound(*ev.variant, r.modes.omega(1) * settings.dt);
  EXPECT_LT(r.vs_nonlinear.rms_normalized[0], bound) << ev.full_name();
  EXPECT_LT(r.vs_nonlinear.rms_normalized[1], bound) << ev.full_name();
}

// The measured frequencies equal the same estimator's on the nonlinear
// reference. Even a first-order scheme's frequency error is second order in
// dt: at dt 1e-3, (omega dt)^2 / 24 = 1.5e-6 for semi-implicit Euler (as
// measured), and 5.6e-5 measured for explicit Euler, whose growing
// amplitude also shifts the pendulum's amplitude-dependent frequency; the
// bound is 2 (omega_2 dt)^2 = 7.2e-5. An unconverged solver's error is
// larger but as much second order (ODE's QuickStep: 7.0e-4 at dt 1e-3,
// 7.1e-6 at 1e-4, 19 (omega_2 dt)^2): 30 (omega_2 dt)^2. Under accuracy
// control, 1e2 times the accuracy.
TEST_P(ConformanceTest, MeasuredFrequenciesMatchTheReference) {
  const EngineVariant& ev = GetParam();
  MODALBENCH_SKIP_IF_DEVIATES(ev);
  const RunResult r = run(ev, scenario("paper"), {});
  const double w_dt = r.modes.omega(1) * r.dt;
  const double factor = ev.variant->unconverged_solver ? 30.0 : 2.0;
  const double bound =
      ev.variant->accuracy > 0.0
          ? 1e2 * ev.variant->accuracy
          : std::max(1e-8, factor * std::pow(w_dt, std::max(2, ev.variant->order)));
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(r.measured.omega(i) / r.reference_fit.omega(i), 1.0, bound)
        << ev.full_name() << " mode " << i + 1;
  }
}

TEST_P(ConformanceTest, SameJobGivesBitIdenticalTrajectories) {
  const EngineVariant& ev = GetParam();
  const Scenario s = scenario("large-amplitude", {{"duration", "1"}});
  const RunResult a = run(ev, s, {});
  const RunResult b = run(ev, s, {});
  ASSERT_EQ(a.trajectory.q.size(), b.trajectory.q.size());
  for (std::size_t k = 0; k < a.trajectory.q.size(); ++k) {
    ASSERT_EQ(a.trajectory.q[k], b.trajectory.q[k]) << "step " << k;
    ASSERT_EQ(a.trajectory.t[k], b.trajectory.t[k]) << "step " << k;
  }
}

// engine_steps (the timing binary's engine_step/ benchmarks) takes the steps
// that step() takes: the same engine calls without the adapter's work around
// them, so what it times is this system. Bit for bit, except for a variant
// whose solver is seeded by the adapter and left unseeded here (QuickStep's
// random constraint order), which must still agree to its solver's error.
TEST_P(ConformanceTest, EngineStepsTakeTheAdaptersSteps) {
  const EngineVariant& ev = GetParam();
  const Scenario s = scenario("large-amplitude");
  constexpr int kSteps = 500;
  auto adapter = build_or_fail(ev, s, 1e-3);
  auto engine = build_or_fail(ev, s, 1e-3);
  ASSERT_TRUE(adapter && engine);
  adapter->set_state(s.initial_state());
  engine->set_state(s.initial_state());
  for (int i = 0; i < kSteps; ++i) adapter->step();
  engine->engine_steps(kSteps);
  const PlanarState a = adapter->state();
  const PlanarState e = engine->state();
  const double tol = ev.variant->unconverged_solver ? 1e-3 : 0.0;
  EXPECT_NEAR(e.theta, a.theta, tol);
  EXPECT_NEAR(e.x, a.x, tol);
  EXPECT_NEAR(e.thetadot, a.thetadot, 10 * tol);
  EXPECT_NEAR(e.xdot, a.xdot, 10 * tol);
  EXPECT_GT(std::abs(e.theta - s.initial_state().theta()), 1e-3) << "engine_steps did not step";
}

// Simulations of different springs, stepped at the same time in two
// threads, each give what they give alone: nothing of one leaks into the
// other through an engine's process-wide state (MuJoCo's passive-force
// callback, ODE's threading and random generator, Bullet's shared fixed
// body).
TEST_P(ConformanceTest, ParallelThreadsGiveTheResultsOfRunsAlone) {
  const EngineVariant& ev = GetParam();
  const Scenario soft = scenario("paper", {{"duration", "1"}});
  const Scenario stiff = scenario("stiff", {{"duration", "1"}});
  const RunResult soft_alone = run(ev, soft, {});
  const RunResult stiff_alone = run(ev, stiff, {});
  RunResult soft_together, stiff_together;
  std::thread a([&] { soft_together = run(ev, soft, {}); });
  std::thread b([&] { stiff_together = run(ev, stiff, {}); });
  a.join();
  b.join();
  EXPECT_EQ(soft_together.trajectory.q, soft_alone.trajectory.q) << ev.full_name();
  EXPECT_EQ(stiff_together.trajectory.q, stiff_alone.trajectory.q) << ev.full_name();
}

// A point-mass bob has no rotational inertia: an engine either models it
// correctly or refuses it with a reason, never builds something else.
TEST_P(ConformanceTest, ZeroInertiaIsBuiltRightOrRefused) {
  const EngineVariant& ev = GetParam();
  const Scenario s = scenario("paper-point-mass", {{"duration", "2"}});
  BuildResult b = ev.engine->build(s, *ev.variant, 1e-4, {});
  if (!b.simulation) {
    EXPECT_NE(b.refusal.find("bob_radius"), std::string::npos) << b.refusal;
    EXPECT_THROW(run(ev, s, {}), RefusedError);
    return;
  }
  // Built: how right is an accuracy check, which a variant that changes the
  // system cannot pass.
  MODALBENCH_SKIP_IF_DEVIATES(ev);
  RunSettings settings;
  settings.dt = 1e-4;
  const RunResult r = run(ev, s, settings);
  EXPECT_LT(r.vs_nonlinear.rms_normalized[0],
            error_bound(*ev.variant, r.modes.omega(1) * settings.dt));
}

// A run that blows up is reported as diverged, with its time, not a crash:
// the stiff spring (omega_2 = 48 rad/s) at dt 0.1 s is beyond every explicit
// scheme's stability limit.
TEST_P(ConformanceTest, BlowUpIsReportedAsDivergence) {
  const EngineVariant& ev = GetParam();
  RunSettings settings;
  settings.dt = 0.1;
  const RunResult r = run(ev, scenario("stiff"), settings);
  if (r.diverged) {
    EXPECT_GT(r.diverged_at, 0.0);
    EXPECT_LT(r.steps, r.planned_steps + 1);
    for (const State& q : r.trajectory.q) ASSERT_TRUE(std::isfinite(q.theta()));
  } else {
    EXPECT_EQ(r.steps, r.planned_steps);
  }
}

TEST_P(ConformanceTest, UnknownEngineOptionIsRejected) {
  const EngineVariant& ev = GetParam();
  RunSettings settings;
  settings.options = {{"no_such_option", "1"}};
  EXPECT_THROW(run(ev, scenario("paper", {{"duration", "0.01"}}), settings), InputError);
}

// A simulation reset with set_state steps exactly as a new one: nothing of
// the run before (a warm-started joint solver's cached impulses, an
// integrator's start-up, a clock, forces) reaches the steps after. One
// simulation steps 300 steps of `large-amplitude` (its joints loaded), is
// reset to the initial state and steps 300 more beside one just built: bit
// for bit the same.
TEST_P(ConformanceTest, ResetSimulationStepsExactlyLikeANewOne) {
  const EngineVariant& ev = GetParam();
  const Scenario s = scenario("large-amplitude", {{"F0", "1"}, {"Omega", "4.5"}, {"c_x", "1"}});
  auto reset = build_or_fail(ev, s, 1e-3);
  ASSERT_TRUE(reset);
  for (int i = 0; i < 300; ++i) reset->step();
  reset->set_state(s.initial_state());
  auto fresh = build_or_fail(ev, s, 1e-3);
  ASSERT_TRUE(fresh);
  for (int i = 0; i < 300; ++i) {
    reset->step();
    fresh->step();
    ASSERT_EQ(reset->state(), fresh->state()) << ev.full_name() << " step " << i + 1;
    ASSERT_EQ(reset->time(), fresh->time()) << ev.full_name() << " step " << i + 1;
  }
}

// What a variant declares of itself agrees with what its built model says:
// the precision (the first word of engine_info's "precision"), which readers
// of the results take without building a model, and the engine's version.
TEST_P(ConformanceTest, DeclaredPrecisionIsTheBuiltModels) {
  const EngineVariant& ev = GetParam();
  const Scenario s = scenario("paper");
  const BuildResult b = ev.engine->build(s, *ev.variant, s.dt, {});
  ASSERT_TRUE(b.simulation) << b.refusal;
  EXPECT_EQ(testing::declared_precision(b.info), ev.variant->precision)
      << ev.full_name() << ": engine_info precision '" << testing::info_value(b.info, "precision")
      << "'";
}

TEST_P(ConformanceTest, EngineVersionIsTheBuiltModels) {
  const EngineVariant& ev = GetParam();
  ASSERT_TRUE(ev.engine->version != nullptr) << ev.engine->name << " declares no version function";
  const std::string version = ev.engine->version();
  const Scenario s = scenario("paper");
  const BuildResult b = ev.engine->build(s, *ev.variant, s.dt, {});
  ASSERT_TRUE(b.simulation) << b.refusal;
  EXPECT_FALSE(version.empty()) << ev.engine->name;
  EXPECT_EQ(testing::info_value(b.info, "engine_version"), version) << ev.full_name();
}

std::string test_name(const ::testing::TestParamInfo<EngineVariant>& info) {
  std::string name = info.param.full_name();
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(Registered, ConformanceTest, ::testing::ValuesIn(all_variants()),
                         test_name);

}  // namespace
}  // namespace modalbench::conformance
