// Tests where Rapier (its f32 WebAssembly build, an external engine) needs
// its own: the multibody's hidden hinge damping and its cancellation, its
// joints built at the state's pose, its velocities set and read, the
// forces held through the substeps, the impulse joints' step, the refused
// point mass and the version.
#include <cmath>
#include <initializer_list>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/integrators.h"
#include "core/model.h"
#include "engines/registry.h"
#include "tests/support.h"

namespace modalbench {
namespace {

std::unique_ptr<Simulation> build(const std::string& name, const Scenario& s,
                                  const EngineOptions& options = {}) {
  const EngineVariant ev = find_variant(name);
  BuildResult b = ev.engine->build(s, *ev.variant, s.dt, options);
  EXPECT_TRUE(b.simulation) << name << ": " << b.refusal;
  return std::move(b.simulation);
}

Scenario scenario(const std::string& name, std::initializer_list<Override> overrides = {}) {
  return find_scenario(name, std::span<const Override>(overrides.begin(), overrides.size()));
}

// E at the end of the scenario relative to E(0), minus 1.
double energy_change(Simulation& sim, const Scenario& s) {
  for (std::int64_t i = 0; i < s.steps(s.dt); ++i) sim.step();
  const Parameters& p = s.parameters;
  return energy(p, sim.state()) / energy(p, s.initial_state()) - 1.0;
}

// Trap (version, README): the hello gives RAPIER.version(), the version of
// the bindings the package is built from, which is the package's.
TEST(RapierTest, VersionIsRapiersOwn) {
  EXPECT_EQ(find_variant("rapier:multibody").engine->version(), "0.21.0");
}

// Trap (hidden multibody hinge damping, README): in one substep, Rapier's
// multibody is core's semi-implicit Euler with an implicit hinge damping of
// exactly 0.1 N m s/rad on an undamped system; 1 % more or less is far off.
TEST(RapierTest, MultibodyHingeCarriesAHiddenDampingOfOneTenth) {
  const Scenario s = scenario("paper", {{"duration", "2"}});
  auto with = [&](double c) {
    Parameters p = s.parameters;
    p.c_theta = c;
    return [p](const Parameters&, const PlanarState& q, double dt, double t) {
      return semi_implicit_euler_implicit_damping_step(p, q, dt, t);
    };
  };
  for (const auto& [c, bound] :
       {std::pair{0.1, 2e-6}, std::pair{0.099, -1e-5}, std::pair{0.101, -1e-5}}) {
    const auto sim = build("rapier:multibody", s, {{"iterations", "1"}});
    ASSERT_TRUE(sim);
    const double d = testing::max_theta_difference(*sim, s, with(c));
    RecordProperty("hidden_damping_" + fmt::format("{}", c), fmt::format("{:.2e}", d));
    if (bound > 0) {
      EXPECT_LT(d, bound) << "c_theta " << c;
    } else {
      EXPECT_GT(d, -bound) << "c_theta " << c;
    }
  }
  // At Rapier's defaults the damping takes a tenth of the energy in 2 s.
  const auto sim = build("rapier:multibody", s);
  ASSERT_TRUE(sim);
  const double loss = energy_change(*sim, s);
  RecordProperty("energy_change_defaults", fmt::format("{:.3e}", loss));
  EXPECT_LT(loss, -0.1);
}

// Trap (hidden multibody hinge damping, README): the cancelling torque
// leaves core's semi-implicit Euler, on the free and the damped system.
TEST(RapierTest, MultibodySieCancelsTheHiddenDamping) {
  for (const char* name : {"paper", "damped"}) {
    const Scenario s = scenario(name, {{"duration", "2"}});
    const auto sim = build("rapier:multibody-sie", s);
    ASSERT_TRUE(sim);
    EXPECT_LT(testing::max_theta_difference(*sim, s, semi_implicit_euler_step), 1e-6) << name;
  }
}

// Traps (multibody joints snap to coordinate 0, multibody velocities cannot
// be set, stale multibody velocities; README): a moving state set on a
// multibody reads back, and each step from it is core's step from the
// state read before it, velocities included.
TEST(RapierTest, MultibodyStateIsSetAndReadBack) {
  const Scenario s =
      scenario("paper", {{"c_theta", "0.1"}, {"c_x", "1"}, {"F0", "1"}, {"Omega", "4.5"}});
  const auto sim = build("rapier:multibody-sie", s);
  ASSERT_TRUE(sim);
  const PlanarState moving{0.3, 0.05, 0.7, -0.2};
  sim->set_state(moving);
  EXPECT_LT(testing::max_difference(sim->state(), moving), 1e-6);
  EXPECT_LT(testing::one_step_difference(*sim, s.parameters, s.dt, 20, semi_implicit_euler_step),
            1e-6);
}

// Core's semi-implicit Euler in n substeps of dt / n, gravity taken at
// each substep and the spring's generalised forces held at those of the
// step's start: Rapier's step with the spring added before it.
PlanarState held_spring_substeps(const Parameters& p, const PlanarState& s, double dt, int n) {
  Parameters free = p;
  free.k = 0.0;
  const Accelerations all = accelerations(p, s.theta, s.x);
  const Accelerations gravity = accelerations(free, s.theta, s.x);
  const double spring_theta = all.theta - gravity.theta;
  const double spring_x = all.x - gravity.x;
  const double h = dt / n;
  PlanarState q = s;
  for (int i = 0; i < n; ++i) {
    const Accelerations a = accelerations(free, q.theta, q.x);
    q.thetadot += h * (a.theta + spring_theta);
    q.xdot += h * (a.x + spring_x);
    q.theta += h * q.thetadot;
    q.x += h * q.xdot;
  }
  return q;
}

// Trap (forces held through the substeps, README): at Rapier's defaults
// the impulse-jointed system is core's semi-implicit Euler in 4 substeps
// with the spring held at the step's start (the model_deviation of
// rapier:impulse), far from semi-implicit Euler at dt.
TEST(RapierTest, ImpulseIsFourSubstepsWithTheSpringHeld) {
  const Scenario s = scenario("paper");
  const auto sim = build("rapier:impulse", s);
  ASSERT_TRUE(sim);
  const double held = testing::max_theta_difference(
      *sim, s, [](const Parameters& p, const PlanarState& q, double dt, double) {
        return held_spring_substeps(p, q, dt, 4);
      });
  const auto again = build("rapier:impulse", s);
  ASSERT_TRUE(again);
  const double sie = testing::max_theta_difference(*again, s, semi_implicit_euler_step);
  RecordProperty("difference_held_spring", fmt::format("{:.2e}", held));
  RecordProperty("difference_sie", fmt::format("{:.2e}", sie));
  EXPECT_LT(held, 1e-4);
  EXPECT_GT(sie, 1e-3);
}

// Trap (forces held through the substeps, README): the held spring gains
// energy in proportion to dt (a first-order step that is not symplectic);
// without the spring (gravity and the joints re-evaluated every substep)
// the energy holds, and in one substep it does not grow.
TEST(RapierTest, HeldSpringGainsEnergyInProportionToDt) {
  auto gain = [](const char* variant, std::initializer_list<Override> overrides) {
    const Scenario s = scenario("paper", overrides);
    const auto sim = build(variant, s);
    return sim ? energy_change(*sim, s) : HUGE_VAL;
  };
  const double coarse = gain("rapier:impulse", {{"duration", "2"}, {"dt", "1e-3"}});
  const double fine = gain("rapier:impulse", {{"duration", "2"}, {"dt", "5e-4"}});
  RecordProperty("energy_change_1e-3", fmt::format("{:.2e}", coarse));
  RecordProperty("energy_change_5e-4", fmt::format("{:.2e}", fine));
  EXPECT_GT(fine, 1e-3);
  EXPECT_NEAR(coarse / fine, 2.0, 0.2);
  // Without it, or in one substep, what is left is a symplectic step's
  // swing.
  EXPECT_LT(std::abs(gain("rapier:impulse", {{"duration", "2"}, {"k", "0"}})), coarse / 10);
  EXPECT_LT(std::abs(gain("rapier:impulse-single-substep", {{"duration", "2"}})), coarse / 10);
}

// Trap (impulse joints' step, README): in one substep the impulse joints
// differ from core's semi-implicit Euler in proportion to dt, not by
// round-off: halving dt halves the difference.
TEST(RapierTest, ImpulseSingleSubstepDiffersFromSieInProportionToDt) {
  auto difference = [](const char* dt) {
    const Scenario s = scenario("paper", {{"dt", dt}});
    const auto sim = build("rapier:impulse-single-substep", s);
    return sim ? testing::max_theta_difference(*sim, s, semi_implicit_euler_step) : HUGE_VAL;
  };
  const double coarse = difference("1e-3");
  const double fine = difference("5e-4");
  RecordProperty("difference_1e-3", fmt::format("{:.2e}", coarse));
  RecordProperty("difference_5e-4", fmt::format("{:.2e}", fine));
  EXPECT_GT(coarse, 1e-5);
  EXPECT_NEAR(coarse / fine, 2.0, 0.2);
}

// Trap (zero inertia, README): an impulse-jointed point-mass bob is
// refused (Rapier locks a body's rotation when its inertia is 0); the
// multibody's hinge carries m1 L^2 itself and builds it right.
TEST(RapierTest, PointMassRefusedWithImpulseJointsBuiltWithMultibody) {
  const Scenario s = scenario("paper-point-mass");
  for (const char* name : {"rapier:impulse", "rapier:impulse-single-substep"}) {
    const EngineVariant ev = find_variant(name);
    const BuildResult b = ev.engine->build(s, *ev.variant, s.dt, {});
    EXPECT_FALSE(b.simulation) << name;
    EXPECT_NE(b.refusal.find("zero inertia"), std::string::npos) << name << ": " << b.refusal;
  }
  const auto sim = build("rapier:multibody-sie", s);
  ASSERT_TRUE(sim);
  EXPECT_LT(testing::max_theta_difference(*sim, s, semi_implicit_euler_step), 1e-6);
}

}  // namespace
}  // namespace modalbench
