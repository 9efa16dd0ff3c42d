// The conformance suite (conformance_test.cc), on what a semi-implicit Euler
// variant must do of the damping and the forcing (docs/model.md): treat the
// damping as its Variant::damping declares, take the forcing at the step's
// start, give each term its sign, and keep its order on `forced`; and the
// ladders that show these tests can tell the schemes apart.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <tuple>
#include <utility>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/integrators.h"
#include "core/reference.h"
#include "tests/engines/conformance.h"
#include "tests/support.h"

namespace modalbench::conformance {
namespace {

// Trap (first-order integrators are one scheme, docs/engine-traps.md): the
// first-order engine integrators are all one semi-implicit Euler step of the
// equations of motion. Against core's, a variant of that scheme disagrees by no
// more than its formulation allows; anything larger is an adapter bug (sign,
// inertia, force, timing).
TEST_P(ConformanceTest, SemiImplicitEulerVariantsMatchCoresStep) {
  const EngineVariant& ev = GetParam();
  if (ev.variant->scheme != Scheme::kSemiImplicitEuler) {
    GTEST_SKIP() << ev.full_name() << " is not a semi-implicit Euler scheme";
  }
  const Scenario s = scenario("paper");
  const auto sim = build_or_fail(ev, s, s.dt);
  ASSERT_TRUE(sim);
  const double worst = testing::max_theta_difference(*sim, s, semi_implicit_euler_step);
  RecordProperty("max_theta_difference", fmt::format("{:.3e}", worst));
  EXPECT_LE(worst, ev.variant->checks.scheme_tolerance) << ev.full_name();
}

// Damping and forcing (docs/model.md): a semi-implicit Euler variant treats
// the damping of `damped` and `forced` as its Variant::damping declares, the
// force of the step's starting velocities (core's semi_implicit_euler_step)
// or of its new ones (semi_implicit_euler_implicit_damping_step), and takes
// the forcing at the step's starting time on the engine's own clock (k dt, or
// the sum of the steps where the engine keeps it so). Its theta stays within its
// scheme tolerance of the declared scheme over each scenario's full 20 s at
// dt 1e-3, and is farther than that from the other scheme, so the test
// identifies the scheme rather than merely allowing it. Measured: the
// variants that match one scheme to round-off are 1.48e-4 rad from the other
// on `damped` and 6.49e-5 rad on `forced`, far beyond every tolerance (at
// most 1e-6, the ERP correction of the maximal-coordinate engines: 9.7e-8
// and 3.2e-8 rad here). A forcing taken one step late is 2.8e-4 rad off on
// `forced` (ForcedScenarioTellsTheForcingsTime below).
PlanarState core_damping_step(DampingScheme scheme, const Parameters& p, const PlanarState& s,
                              double dt, double t) {
  return scheme == DampingScheme::kExplicit
             ? semi_implicit_euler_step(p, s, dt, t)
             : semi_implicit_euler_implicit_damping_step(p, s, dt, t);
}

void expect_damping_scheme(const EngineVariant& ev, const std::string& scenario_name) {
  const Scenario s = scenario(scenario_name);
  ASSERT_TRUE(is_damped(s.parameters));
  const auto sim = build_or_fail(ev, s, s.dt);
  ASSERT_TRUE(sim);
  const DampingScheme declared = ev.variant->damping;
  const DampingScheme other =
      declared == DampingScheme::kExplicit ? DampingScheme::kImplicit : DampingScheme::kExplicit;
  const auto step_with = [](DampingScheme scheme) {
    return [scheme](const Parameters& p, const PlanarState& q, double dt, double t) {
      return core_damping_step(scheme, p, q, dt, t);
    };
  };
  const testing::ThetaDifferences d =
      testing::max_theta_differences(*sim, s, step_with(declared), step_with(other));
  const char* declared_name = declared == DampingScheme::kExplicit ? "explicit" : "implicit";
  ::testing::Test::RecordProperty(scenario_name + "_max_theta_difference_declared",
                                  fmt::format("{:.3e}", d.first));
  ::testing::Test::RecordProperty(scenario_name + "_max_theta_difference_other",
                                  fmt::format("{:.3e}", d.second));
  const double tol = ev.variant->checks.scheme_tolerance;
  EXPECT_LE(d.first, tol) << ev.full_name() << " on '" << scenario_name << "': " << d.first
                          << " rad from core's step with " << declared_name
                          << " damping (its Variant::damping), " << d.second << " from the other";
  EXPECT_GT(d.second, tol) << ev.full_name() << " on '" << scenario_name << "': only " << d.second
                           << " rad from the scheme it does not declare (" << d.first
                           << " from its own): the test does not tell them apart";
}

TEST_P(ConformanceTest, SemiImplicitEulerVariantsTreatDampingAsDeclared) {
  const EngineVariant& ev = GetParam();
  if (ev.variant->scheme != Scheme::kSemiImplicitEuler) {
    GTEST_SKIP() << ev.full_name() << " is not a semi-implicit Euler scheme";
  }
  expect_damping_scheme(ev, "damped");
}

TEST_P(ConformanceTest, SemiImplicitEulerVariantsTakeTheForcingAtTheStepsStart) {
  const EngineVariant& ev = GetParam();
  if (ev.variant->scheme != Scheme::kSemiImplicitEuler) {
    GTEST_SKIP() << ev.full_name() << " is not a semi-implicit Euler scheme";
  }
  expect_damping_scheme(ev, "forced");
}

// Each term alone, so that none hides behind another (`forced` has no
// torque T0; in `damped` the cart's damping dominates): from the paper's
// start, 5 s at dt 1e-3, with only c_theta = 0.1, only c_x = 1, only
// T0 = 0.2 N m or only F0 = 1 N (Omega 4.5 rad/s), the variant stays within
// its scheme tolerance of its declared scheme (measured: 1e-16 rad in
// reduced coordinates, 1.3e-7 to 3.0e-7 with the ERP correction). A term of
// the wrong sign is 3e-2 rad off or more (EachTermsSignIsVisible).
TEST_P(ConformanceTest, EachDampingAndForcingTermHasItsSign) {
  const EngineVariant& ev = GetParam();
  if (ev.variant->scheme != Scheme::kSemiImplicitEuler) {
    GTEST_SKIP() << ev.full_name() << " is not a semi-implicit Euler scheme";
  }
  for (const auto& [name, value] : {std::pair{"c_theta", "0.1"}, std::pair{"c_x", "1"},
                                    std::pair{"T0", "0.2"}, std::pair{"F0", "1"}}) {
    const Scenario s = scenario("paper", {{"duration", "5"}, {"Omega", "4.5"}, {name, value}});
    const auto sim = build_or_fail(ev, s, s.dt);
    ASSERT_TRUE(sim);
    const DampingScheme declared = ev.variant->damping;
    const double worst = testing::max_theta_difference(
        *sim, s, [declared](const Parameters& p, const PlanarState& q, double dt, double t) {
          return core_damping_step(declared, p, q, dt, t);
        });
    RecordProperty(std::string(name) + "_max_theta_difference", fmt::format("{:.3e}", worst));
    EXPECT_LE(worst, ev.variant->checks.scheme_tolerance)
        << ev.full_name() << " with only " << name;
  }
}

// The largest |theta| difference between core's semi-implicit Euler through
// `s` and the same step with parameters `other`, each step's time `delay`
// later (the ladders below: a term reversed, a forcing taken late).
double core_theta_difference(const Scenario& s, const Parameters& other, double delay) {
  PlanarState right = s.initial_state();
  PlanarState wrong = right;
  double worst = 0.0;
  for (std::int64_t i = 0; i < s.steps(s.dt); ++i) {
    const double t = static_cast<double>(i) * s.dt;
    right = semi_implicit_euler_step(s.parameters, right, s.dt, t);
    wrong = semi_implicit_euler_step(other, wrong, s.dt, t + delay);
    worst = std::max(worst, std::abs(right.theta - wrong.theta));
  }
  return worst;
}

// A term of the wrong sign is far beyond every scheme tolerance: core's
// step with each term reversed, against core's step, on the scenarios above.
TEST(ConformanceLadder, EachTermsSignIsVisible) {
  for (const auto& [name, value, reversed] :
       {std::tuple{"c_theta", "0.1", "-0.1"}, std::tuple{"c_x", "1", "-1"},
        std::tuple{"T0", "0.2", "-0.2"}, std::tuple{"F0", "1", "-1"}}) {
    const Scenario s = scenario("paper", {{"duration", "5"}, {"Omega", "4.5"}, {name, value}});
    Parameters wrong = s.parameters;
    // A negative damping is not a valid scenario; the parameters are set here.
    if (std::string(name) == "c_theta") wrong.c_theta = -wrong.c_theta;
    if (std::string(name) == "c_x") wrong.c_x = -wrong.c_x;
    if (std::string(name) == "T0") wrong.T0 = -wrong.T0;
    if (std::string(name) == "F0") wrong.F0 = -wrong.F0;
    const double worst = core_theta_difference(s, wrong, 0.0);
    RecordProperty(std::string(name) + "_reversed", fmt::format("{:.3e}", worst));
    EXPECT_GT(worst, 1e-4) << name << " reversed (" << reversed << ")";
  }
}

// The observed order on `forced`, log2 of the RMS theta error ratio against
// the nonlinear reference when dt halves, from 4e-3 to 2e-3 over its first
// 5 s (the transient, where the forcing and the free response are of one
// size), for the fixed-step variants of order 2 and more. A forcing (or a
// damping) held at the step's start through a multi-stage integrator's
// stages costs it its order (docs/adding-an-engine.md, Held forces and
// multi-stage integrators): the order falls to 1. Core's rk4_step, stages at
// their own times, gives 3.99 on this ladder and 1.00 with the forcing held
// at the step's start (ForcedLadderTellsAHeldForcingFromStageTimes below;
// measured 4.0031 and 0.9998).
constexpr double kForcedCoarseDt = 4e-3;
constexpr const char* kForcedDuration = "5";

TEST_P(ConformanceTest, ForcedErrorShrinksAtTheVariantsOrder) {
  const EngineVariant& ev = GetParam();
  if (ev.variant->order < 2 || ev.variant->accuracy > 0.0) {
    GTEST_SKIP() << ev.full_name() << " is not a fixed-step scheme of order 2 or more";
  }
  const Scenario s = scenario("forced", {{"duration", kForcedDuration}});
  const double e1 = rms_theta_error(ev, s, kForcedCoarseDt);
  const double e2 = rms_theta_error(ev, s, kForcedCoarseDt / 2);
  const double order = std::log2(e1 / e2);
  RecordProperty("forced_observed_order", fmt::format("{:.4f}", order));
  EXPECT_NEAR(order, ev.variant->order, 0.3)
      << ev.full_name() << ": RMS theta errors " << e1 << " at dt " << kForcedCoarseDt << ", " << e2
      << " at dt " << kForcedCoarseDt / 2;
}

// The ladder above is in the asymptotic range, and tells a forcing taken at
// each stage's time from one held at the step's start: core's rk4_step on
// `forced` against the same nonlinear reference.
double core_rms_theta_error(const Scenario& s, double dt, bool hold_forcing) {
  const NonlinearReference ref(s.parameters, s.initial_state(), s.duration);
  PlanarState q = s.initial_state();
  double sum = 0.0;
  const std::int64_t n = s.steps(dt);
  for (std::int64_t i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) * dt;
    const double e = q.theta - ref.state(std::min(t, s.duration)).theta();
    sum += e * e;
    if (i == n) break;
    if (hold_forcing) {
      // The forcing of the step's start through every stage: the force of
      // time t, whatever the stage's time (a Variant with no stage hook).
      Parameters p = s.parameters;
      const Accelerations f = forcing(s.parameters, t);
      p.F0 = 0.0;
      p.T0 = 0.0;
      const auto held = [&](const PlanarState& z) {
        PlanarState d = derivative(p, z, 0.0);
        d.thetadot += f.theta / pivot_inertia(p);
        d.xdot += f.x / p.m2;
        return d;
      };
      const auto add = [](const PlanarState& a, const PlanarState& b, double h) {
        return PlanarState{a.theta + h * b.theta, a.x + h * b.x, a.thetadot + h * b.thetadot,
                           a.xdot + h * b.xdot};
      };
      const PlanarState k1 = held(q);
      const PlanarState k2 = held(add(q, k1, 0.5 * dt));
      const PlanarState k3 = held(add(q, k2, 0.5 * dt));
      const PlanarState k4 = held(add(q, k3, dt));
      // q + dt/6 (k1 + 2 k2 + 2 k3 + k4)
      q = add(add(add(add(q, k1, dt / 6.0), k2, dt / 3.0), k3, dt / 3.0), k4, dt / 6.0);
    } else {
      q = rk4_step(s.parameters, q, dt, t);
    }
  }
  return std::sqrt(sum / static_cast<double>(n + 1));
}

TEST(ConformanceLadder, ForcedLadderTellsAHeldForcingFromStageTimes) {
  const Scenario s = scenario("forced", {{"duration", kForcedDuration}});
  const double staged = std::log2(core_rms_theta_error(s, kForcedCoarseDt, false) /
                                  core_rms_theta_error(s, kForcedCoarseDt / 2, false));
  const double held = std::log2(core_rms_theta_error(s, kForcedCoarseDt, true) /
                                core_rms_theta_error(s, kForcedCoarseDt / 2, true));
  RecordProperty("rk4_order", fmt::format("{:.4f}", staged));
  RecordProperty("rk4_held_forcing_order", fmt::format("{:.4f}", held));
  EXPECT_NEAR(staged, 4.0, 0.3);
  EXPECT_NEAR(held, 1.0, 0.3);
}

// On `forced`, core's step with the forcing of the step's end, (k + 1) dt,
// is far beyond every scheme tolerance from the one with the forcing of its
// start: SemiImplicitEulerVariantsTakeTheForcingAtTheStepsStart sees a
// forcing taken at the wrong time.
TEST(ConformanceLadder, ForcedScenarioTellsTheForcingsTime) {
  const Scenario s = scenario("forced");
  const double worst = core_theta_difference(s, s.parameters, s.dt);
  RecordProperty("max_theta_difference", fmt::format("{:.3e}", worst));
  EXPECT_GT(worst, 1e-5);
}

}  // namespace
}  // namespace modalbench::conformance
