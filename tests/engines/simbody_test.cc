// Tests where Simbody differs from the other engines: the first stepTo()
// that takes no step, its clock, the accuracy-controlled variant's own step
// counts, and which of its integrators conserve energy.
#include <cmath>

#include <gtest/gtest.h>

#include "engines/registry.h"
#include "engines/run.h"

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

}  // namespace
}  // namespace modalbench
