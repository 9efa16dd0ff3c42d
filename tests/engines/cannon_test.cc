// Tests where cannon-es differs from the other engines: the sphere's box
// inertia, the bodies' default damping, the hinge's unconverged solver and
// soft SPOOK parameters, the solver's tolerance and the cart's rail. Each is a
// trap of engines/cannon/README.md; every figure is measured there.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <span>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "bench/run/run.h"
#include "core/integrators.h"
#include "engines/registry.h"
#include "tests/support.h"

namespace modalbench {
namespace {

using modalbench::testing::info_value;

Scenario scenario(const std::string& name, std::initializer_list<Override> overrides = {}) {
  return find_scenario(name, std::span<const Override>(overrides.begin(), overrides.size()));
}

BuildResult build(const std::string& variant, const Scenario& s,
                  const EngineOptions& options = {}) {
  const EngineVariant ev = find_variant("cannon:" + variant);
  BuildResult b = ev.engine->build(s, *ev.variant, s.dt, options);
  EXPECT_TRUE(b.simulation) << b.refusal;
  return b;
}

RunResult run_with(const std::string& variant, const Scenario& s, const EngineOptions& options) {
  RunSettings settings;
  settings.options = options;
  return run(find_variant("cannon:" + variant), s, settings);
}

// The largest |theta| difference of `variant` (with `options`) over `s` from
// core's semi-implicit Euler with the parameters `core`.
double from_core(const std::string& variant, const Scenario& s, const EngineOptions& options,
                 const Parameters& core) {
  const BuildResult b = build(variant, s, options);
  if (!b.simulation) return HUGE_VAL;
  return testing::max_theta_difference(
      *b.simulation, s, [&core](const Parameters&, const PlanarState& q, double dt, double t) {
        return semi_implicit_euler_step(core, q, dt, t);
      });
}

double max_theta_difference(const RunResult& a, const RunResult& b) {
  double worst = 0.0;
  for (std::size_t k = 0; k < a.trajectory.q.size(); ++k) {
    worst = std::max(worst, std::abs(a.trajectory.q[k].theta() - b.trajectory.q[k].theta()));
  }
  return worst;
}

// The bob's inertia about its centre, as the solver's world-frame inverse
// inertia gives it (the info's bob_inertia_cm).
double solver_inertia(const BuildResult& b) {
  return std::stod(info_value(b.info, "bob_inertia_cm"));
}

// Trap (box inertia, README): cannon-es gives a body the inertia of its
// shapes' bounding box, 2/3 m r^2 for a sphere, not 2/5 m r^2. `default`
// keeps it; `converged` sets the sphere's own, which the solver uses. With
// the box inertia (true_inertia=0) `converged` is core's semi-implicit Euler
// of a bob of radius r sqrt(5/3), whose 2/5 m r'^2 is that box's, and not of
// the scenario's bob.
TEST(CannonTest, SphereGetsItsBoundingBoxsInertiaUnlessSet) {
  const Scenario s = find_scenario("paper");
  const double m1 = s.parameters.m1;
  const double r = s.parameters.bob_radius;
  EXPECT_NEAR(solver_inertia(build("default", s)), 2.0 / 3.0 * m1 * r * r, 1e-15);
  EXPECT_NEAR(solver_inertia(build("converged", s)), 0.4 * m1 * r * r, 1e-15);
  Parameters box = s.parameters;
  box.bob_radius = r * std::sqrt(5.0 / 3.0);
  const double as_box = from_core("converged", s, {{"true_inertia", "0"}}, box);
  const double as_sphere = from_core("converged", s, {{"true_inertia", "0"}}, s.parameters);
  RecordProperty("box_from_core_with_box_inertia", fmt::format("{:.3e}", as_box));
  RecordProperty("box_from_core_with_sphere_inertia", fmt::format("{:.3e}", as_sphere));
  EXPECT_LT(as_box, 1e-6);
  EXPECT_GT(as_sphere, 1e-4);
}

// Trap (default body damping, README): every body is made with a linear and
// an angular damping of 0.01, which world.step applies by scaling each
// velocity by pow(1 - 0.01, dt) after the solver: a viscous damping of rate
// -ln(0.99) per second on every body. `converged` with damping=0.01 is core's
// step with c_theta = -ln(0.99) I and c_x = -ln(0.99) m2, and far from the
// undamped step.
TEST(CannonTest, DefaultBodyDampingIsAViscousDampingOfEveryBody) {
  const Scenario s = find_scenario("paper");
  EXPECT_EQ(info_value(build("default", s).info, "body_damping").rfind("0.01 ", 0), 0u);
  EXPECT_EQ(info_value(build("converged", s).info, "body_damping").rfind("0 ", 0), 0u);
  const double rate = -std::log(1.0 - 0.01);
  Parameters viscous = s.parameters;
  viscous.c_theta = rate * pivot_inertia(s.parameters);
  viscous.c_x = rate * s.parameters.m2;
  const double as_viscous = from_core("converged", s, {{"damping", "0.01"}}, viscous);
  const double as_undamped = from_core("converged", s, {{"damping", "0.01"}}, s.parameters);
  RecordProperty("from_core_viscous", fmt::format("{:.3e}", as_viscous));
  RecordProperty("from_core_undamped", fmt::format("{:.3e}", as_undamped));
  EXPECT_LT(as_viscous, 3e-6);
  EXPECT_GT(as_undamped, 1e-3);
}

// Trap (unconverged hinge, README): at cannon-es's 10 Gauss-Seidel
// iterations the hinge does not converge: the bob leaves its circle and the
// pendulum's frequency falls. `converged` iterates until an iteration
// changes the impulses by less than 1e-13 N s: the same trajectory as 3000
// iterations every step.
TEST(CannonTest, HingeIsUnconvergedAtTenIterations) {
  const Scenario s = find_scenario("paper");
  const RunResult def = run_with("default", s, {});
  const RunResult conv = run_with("converged", s, {});
  const RunResult ten = run_with("converged", s, {{"iterations", "10"}});
  ASSERT_TRUE(def.constraint_drift && conv.constraint_drift);
  const double def_ratio = def.measured.omega(0) / def.reference_fit.omega(0);
  const double conv_ratio = conv.measured.omega(0) / conv.reference_fit.omega(0);
  RecordProperty("default_omega1_ratio", fmt::format("{:.5f}", def_ratio));
  RecordProperty("converged_omega1_ratio", fmt::format("{:.7f}", conv_ratio));
  RecordProperty("default_pivot_drift", fmt::format("{:.3e}", def.constraint_drift->pivot));
  EXPECT_LT(def_ratio, 0.96);
  EXPECT_NEAR(conv_ratio, 1.0, 1e-4);
  EXPECT_GT(def.constraint_drift->pivot, 4e-4);
  EXPECT_LT(conv.constraint_drift->pivot, 1e-6);
  EXPECT_GT(max_theta_difference(ten, conv), 1e-2);
  const Scenario two = scenario("paper", {{"duration", "2"}});
  const double from_fixed = max_theta_difference(
      run_with("converged", two, {}),
      run_with("converged", two, {{"iterations", "3000"}, {"tolerance", "0"}}));
  RecordProperty("converged_from_3000_iterations", fmt::format("{:.3e}", from_fixed));
  EXPECT_LT(from_fixed, 1e-11);
}

// Trap (unconverged hinge, README): the solver converges the slower the
// wider the swing (the pivot's rows grow more nearly parallel in the
// solver's metric): over the first 0.2 s, 1000 iterations are `converged`
// exactly at 5 degrees, where no step needs more, and leave the hinge
// unconverged at 60 degrees.
TEST(CannonTest, SolverConvergesSlowerAtLargeAmplitude) {
  const EngineOptions capped = {{"iterations", "1000"}};
  const Scenario small = scenario("paper", {{"duration", "0.2"}});
  const Scenario large = scenario("large-amplitude", {{"duration", "0.2"}});
  const double at_small =
      max_theta_difference(run_with("converged", small, capped), run_with("converged", small, {}));
  const double at_large =
      max_theta_difference(run_with("converged", large, capped), run_with("converged", large, {}));
  RecordProperty("capped_at_1000_from_converged_5deg", fmt::format("{:.3e}", at_small));
  RecordProperty("capped_at_1000_from_converged_60deg", fmt::format("{:.3e}", at_large));
  EXPECT_EQ(at_small, 0.0);
  EXPECT_GT(at_large, 1e-6);
}

// Trap (solver tolerance, README): GSSolver stops when an iteration's summed
// impulse change falls below its tolerance, 1e-7 N s by default, an absolute
// figure, before the hinge has converged here. `converged` stops at 1e-13.
TEST(CannonTest, DefaultToleranceStopsTheSolverShortOfConvergence) {
  const Scenario s = find_scenario("paper");
  const RunResult conv = run_with("converged", s, {});
  const RunResult tolerant = run_with("converged", s, {{"tolerance", "1e-7"}});
  const double d = max_theta_difference(tolerant, conv);
  RecordProperty("tolerance_1e-7_from_converged", fmt::format("{:.3e}", d));
  EXPECT_GT(d, 1e-7);
}

// What `default` changes (its model_deviation) is cannon-es's defaults and
// nothing else: it is `converged` with each of them set back, bit for bit.
TEST(CannonTest, DefaultIsConvergedWithCannonsDefaults) {
  const Scenario s = find_scenario("paper");
  const RunResult def = run_with("default", s, {});
  const RunResult set_back = run_with("converged", s,
                                      {{"iterations", "10"},
                                       {"tolerance", "1e-7"},
                                       {"damping", "0.01"},
                                       {"stiffness", "1e7"},
                                       {"relaxation", "4"},
                                       {"spook_at_dt", "0"},
                                       {"true_inertia", "0"}});
  EXPECT_EQ(def.trajectory.q, set_back.trajectory.q);
}

// Trap (soft hinge, README): cannon-es's equations are SPOOK constraints,
// made with stiffness 1e7 and relaxation 4 for a step of 1/60 s whatever the
// world's step. At dt 1e-3 that corrects the bob's drift off its circle
// slowly; the same stiffness at the world's step is compliant. Both leave
// core's semi-implicit Euler by several 1e-6 rad where `converged`'s rigid
// hinge at the world's step stays within its scheme tolerance.
TEST(CannonTest, CannonsSpookParametersMakeTheHingeSoft) {
  const Scenario s = find_scenario("paper");
  const double rigid = from_core("converged", s, {}, s.parameters);
  const double at_sixtieth =
      from_core("converged", s, {{"spook_at_dt", "0"}, {"stiffness", "1e7"}}, s.parameters);
  const double compliant = from_core("converged", s, {{"stiffness", "1e7"}}, s.parameters);
  RecordProperty("rigid_at_dt", fmt::format("{:.3e}", rigid));
  RecordProperty("cannon_spook_at_one_sixtieth", fmt::format("{:.3e}", at_sixtieth));
  RecordProperty("stiffness_1e7_at_dt", fmt::format("{:.3e}", compliant));
  EXPECT_LT(rigid, 1e-6);
  EXPECT_GT(at_sixtieth, 3e-6);
  EXPECT_GT(compliant, 3e-6);
}

// The cart is held on its rail by its factors, not by a constraint: it
// never leaves it, at any iteration count.
TEST(CannonTest, CartStaysOnItsRailExactly) {
  const Scenario s = find_scenario("paper");
  for (const char* variant : {"default", "converged"}) {
    const RunResult r = run_with(variant, s, {});
    ASSERT_TRUE(r.constraint_drift) << variant;
    EXPECT_EQ(r.constraint_drift->rail, 0.0) << variant;
  }
}

// The version is cannon-es's: the package's version is the engine's own.
TEST(CannonTest, VersionIsCannonEss) {
  EXPECT_EQ(info_value(build("default", find_scenario("paper")).info, "engine_version"), "0.20.0");
}

}  // namespace
}  // namespace modalbench
