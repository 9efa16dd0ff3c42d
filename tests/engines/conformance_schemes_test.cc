// The conformance suite (conformance_test.cc), on the first-order variants:
// each is one of core's first-order schemes, and no other, or says why not,
// and its energy behaves as that scheme's does.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/integrators.h"
#include "tests/engines/conformance.h"
#include "tests/support.h"

namespace modalbench::conformance {
namespace {

// ---------------------------------------------------------------------------
// Every first-order variant is one of core's schemes, or says why not.
//
// The first-order schemes of core/integrators.h an engine's step can be:
// velocities first with the damping explicit or implicit, positions first
// (damping explicit, forcing at the step's end), forward Euler.
using CoreStep = PlanarState (*)(const Parameters&, const PlanarState&, double, double);
struct CoreScheme {
  const char* name;
  CoreStep step;
};
constexpr CoreScheme kFirstOrderSchemes[] = {
    {"semi-implicit Euler (velocities first), damping explicit", &semi_implicit_euler_step},
    {"semi-implicit Euler (velocities first), damping implicit",
     &semi_implicit_euler_implicit_damping_step},
    {"semi-implicit Euler, positions first", &semi_implicit_euler_positions_first_step},
    {"forward Euler", &explicit_euler_step},
};

bool first_order_fixed_step(const Variant& v) { return v.order == 1 && v.accuracy == 0.0; }

// The core scheme a variant declares (its index in kFirstOrderSchemes), or
// -1 when it declares none.
int declared_core_scheme(const Variant& v) {
  switch (v.scheme) {
    case Scheme::kSemiImplicitEuler:
      return v.damping == DampingScheme::kExplicit ? 0 : 1;
    case Scheme::kSemiImplicitEulerPositionsFirst:
      return v.damping == DampingScheme::kExplicit ? 2 : -1;
    case Scheme::kExplicitRungeKutta:
      return v.order == 1 ? 3 : -1;
    case Scheme::kOther:
      return -1;
  }
  return -1;
}

// The scenarios a first-order variant is identified on, each for its full
// duration at its own dt (1e-3): undamped, damped (free decay), forced.
constexpr const char* kIdentificationScenarios[] = {"paper", "damped", "forced"};

// A variant that declares a core scheme declares no reason for having none,
// and one that declares none says why (VariantChecks::no_core_scheme), in a
// sentence visible here and in the test's output: today ODE's QuickStep at
// its default iterations and Simbody's step-doubling Euler.
TEST_P(ConformanceTest, EveryFirstOrderVariantIsACoreSchemeOrSaysWhyNot) {
  const EngineVariant& ev = GetParam();
  const Variant& v = *ev.variant;
  if (!first_order_fixed_step(v)) GTEST_SKIP() << ev.full_name() << " is not first order";
  const int declared = declared_core_scheme(v);
  if (declared >= 0) {
    RecordProperty("core_scheme", kFirstOrderSchemes[declared].name);
    EXPECT_TRUE(v.checks.no_core_scheme.empty())
        << ev.full_name() << " declares " << kFirstOrderSchemes[declared].name
        << " and also why it is none: '" << v.checks.no_core_scheme << "'";
    EXPECT_GT(v.checks.scheme_tolerance, 0.0)
        << ev.full_name() << " declares no checks.scheme_tolerance";
    return;
  }
  RecordProperty("no_core_scheme", std::string(v.checks.no_core_scheme));
  EXPECT_GT(v.checks.no_core_scheme.size(), 20u)
      << ev.full_name()
      << " is first order, declares none of core's schemes (Variant::scheme, ::damping) and does "
         "not say why (VariantChecks::no_core_scheme)";
}

// Steps `sim` beside every core scheme through the scenario from its initial
// state (each core step taken at the engine's clock's time), and returns the
// largest |theta| difference from each.
std::array<double, std::size(kFirstOrderSchemes)> theta_differences_from_core(Simulation& sim,
                                                                              const Scenario& s) {
  std::array<PlanarState, std::size(kFirstOrderSchemes)> q;
  q.fill(s.initial_state());
  std::array<double, std::size(kFirstOrderSchemes)> worst{};
  for (std::int64_t i = 0; i < s.steps(s.dt); ++i) {
    const double t = sim.time();
    sim.step();
    const double theta = sim.state().theta();
    for (std::size_t j = 0; j < q.size(); ++j) {
      q[j] = kFirstOrderSchemes[j].step(s.parameters, q[j], s.dt, t);
      // A diverging core scheme (forward Euler on `paper` does not) counts
      // as infinitely far.
      const double d = std::abs(theta - q[j].theta);
      worst[j] = std::max(worst[j], std::isfinite(d) ? d : HUGE_VAL);
    }
  }
  return worst;
}

// One step from a moving state with every damping and forcing term on,
// taken at a time where the forcing acts (the state set, then the engine
// stepped to t = 0.25 s and each of the next 20 steps compared from the
// engine's own state before it): the largest difference of any coordinate
// from each core scheme.
std::array<double, std::size(kFirstOrderSchemes)> one_step_differences_from_core(
    Simulation& sim, const Parameters& p, double dt) {
  std::array<double, std::size(kFirstOrderSchemes)> worst{};
  sim.set_state({0.1, 0.02, 0.5, -0.3});
  const auto settle = static_cast<int>(std::lround(0.25 / dt));
  for (int i = 0; i < settle; ++i) sim.step();
  for (int i = 0; i < 20; ++i) {
    const PlanarState before = sim.state();
    const double t = sim.time();
    sim.step();
    const PlanarState after = sim.state();
    for (std::size_t j = 0; j < worst.size(); ++j) {
      const double d = testing::max_difference(after, kFirstOrderSchemes[j].step(p, before, dt, t));
      worst[j] = std::max(worst[j], d);
    }
  }
  return worst;
}

// Trap (first-order integrators are one scheme, docs/engine-traps.md),
// for every first-order variant: over each identification scenario, the
// variant stays within its scheme tolerance of the core scheme it declares;
// and every other core scheme is beyond that tolerance on one of them, or
// in one step from a moving state (below), so that the declared scheme is
// the only one the variant matches. (`forced` starts at rest where the
// forcing is 0: there the positions of the velocities-first and
// positions-first steps are the same in exact arithmetic, each velocity one
// step behind the other, so that scenario tells them apart only through
// the velocities, which the one-step test compares.)
TEST_P(ConformanceTest, FirstOrderVariantsMatchTheirCoreSchemeAndNoOther) {
  const EngineVariant& ev = GetParam();
  const Variant& v = *ev.variant;
  const int declared = first_order_fixed_step(v) ? declared_core_scheme(v) : -1;
  if (declared < 0) GTEST_SKIP() << ev.full_name() << " declares no first-order core scheme";
  const double tol = v.checks.scheme_tolerance;
  std::array<bool, std::size(kFirstOrderSchemes)> told_apart{};
  for (const char* name : kIdentificationScenarios) {
    const Scenario s = scenario(name);
    const auto sim = build_or_fail(ev, s, s.dt);
    ASSERT_TRUE(sim);
    const auto d = theta_differences_from_core(*sim, s);
    for (std::size_t j = 0; j < d.size(); ++j) {
      RecordProperty(fmt::format("{}_{}", name, j), fmt::format("{:.3e}", d[j]));
      if (d[j] > tol) told_apart[j] = true;
    }
    EXPECT_LE(d[static_cast<std::size_t>(declared)], tol)
        << ev.full_name() << " on '" << name << "': " << d[static_cast<std::size_t>(declared)]
        << " rad from core's " << kFirstOrderSchemes[declared].name
        << " (declared), beyond its scheme tolerance " << tol;
  }
  Scenario one = scenario(
      "paper", {{"c_theta", "0.1"}, {"c_x", "1"}, {"T0", "0.2"}, {"F0", "1"}, {"Omega", "4.5"}});
  const auto sim = build_or_fail(ev, one, one.dt);
  ASSERT_TRUE(sim);
  const auto d = one_step_differences_from_core(*sim, one.parameters, one.dt);
  for (std::size_t j = 0; j < d.size(); ++j) {
    RecordProperty(fmt::format("one_step_{}", j), fmt::format("{:.3e}", d[j]));
    if (d[j] > tol) told_apart[j] = true;
  }
  EXPECT_LE(d[static_cast<std::size_t>(declared)], tol)
      << ev.full_name() << ": one step " << d[static_cast<std::size_t>(declared)] << " from core's "
      << kFirstOrderSchemes[declared].name << " (declared)";
  for (std::size_t j = 0; j < told_apart.size(); ++j) {
    if (static_cast<int>(j) == declared) continue;
    EXPECT_TRUE(told_apart[j]) << ev.full_name() << " is as close to core's "
                               << kFirstOrderSchemes[j].name << " as to the scheme it declares, "
                               << kFirstOrderSchemes[declared].name;
  }
}

// The energy's secular change over `paper` (no damping, no forcing): the
// mean of E over the run's last second minus that over its first, relative
// to E(0). A symplectic step's energy swings at O(omega dt) about a constant
// and does not drift: what remains is the swing's phase, +1.37e-4 for
// core's velocities-first step on `paper` at dt 1e-3 and -1.37e-4 for its
// positions-first one; forward Euler's grows, +0.24. A force taken at the
// wrong time makes a symplectic engine's step explicit in that force:
// Chipmunk with the spring set before cpSpaceStep (its positions move
// first) gives +0.11.
template <typename States>
double secular_energy_change(const Parameters& p, const States& q, double dt) {
  const auto window = static_cast<std::size_t>(std::lround(1.0 / dt));
  const double e0 = energy(p, q.front());
  double first = 0.0;
  double last = 0.0;
  for (std::size_t k = 0; k < window; ++k) {
    first += energy(p, q[k]);
    last += energy(p, q[q.size() - 1 - k]);
  }
  return (last - first) / static_cast<double>(window) / e0;
}

// The same of core's scheme `c` on the scenario at step dt.
double core_secular_energy_change(const CoreScheme& c, const Scenario& s, double dt) {
  std::vector<PlanarState> q{s.initial_state()};
  for (std::int64_t i = 0; i < s.steps(dt); ++i) {
    q.push_back(c.step(s.parameters, q.back(), dt, static_cast<double>(i) * dt));
  }
  return secular_energy_change(s.parameters, q, dt);
}

// Trap (forces set at the wrong time, docs/engine-traps.md): every
// first-order variant's energy on `paper` at dt 1e-3 behaves as its scheme
// does. One that declares a core scheme changes its energy as that scheme
// does, to 1e-3 of E(0) (measured: 5e-13 in reduced coordinates, 5e-7 with
// ODE's and Bullet's ERP, 1.2e-4 for Chipmunk at its default error bias,
// whose bob rides outside its circle), forward Euler's to 1 % of it; one
// that declares none (each is a symplectic step with a joint solver of its
// own) has no secular change beyond 1e-2 (ODE's QuickStep at 20
// iterations: -1.5e-3). A force taken at the wrong time (+0.11, above) fails
// either, whatever the variant declares.
TEST_P(ConformanceTest, FirstOrderEnergyBehavesAsTheDeclaredScheme) {
  const EngineVariant& ev = GetParam();
  MODALBENCH_SKIP_IF_DEVIATES(ev);
  const Variant& v = *ev.variant;
  if (!first_order_fixed_step(v)) GTEST_SKIP() << ev.full_name() << " is not first order";
  const Scenario s = scenario("paper");
  const RunResult r = run(ev, s, {});
  ASSERT_FALSE(r.diverged);
  const double change = secular_energy_change(s.parameters, r.trajectory.q, r.dt);
  RecordProperty("secular_energy_change", fmt::format("{:.3e}", change));
  const int declared = declared_core_scheme(v);
  if (declared < 0) {
    EXPECT_LT(std::abs(change), 1e-2)
        << ev.full_name() << ": the energy of `paper` changes by " << change
        << " over 10 s at dt 1e-3; a symplectic step's does not drift (forward Euler: +0.24). A "
           "force taken at the wrong time?";
    return;
  }
  const CoreScheme& c = kFirstOrderSchemes[declared];
  const double expected = core_secular_energy_change(c, s, r.dt);
  RecordProperty("core_secular_energy_change", fmt::format("{:.3e}", expected));
  if (c.step == &explicit_euler_step) {
    EXPECT_NEAR(change / expected, 1.0, 0.01)
        << ev.full_name() << ": energy change " << change << ", core's forward Euler " << expected;
    return;
  }
  EXPECT_NEAR(change, expected, 1e-3)
      << ev.full_name() << ": the energy of `paper` changes by " << change
      << " over 10 s at dt 1e-3, core's " << c.name << " by " << expected
      << " (forward Euler: +0.24). A force taken at the wrong time?";
}

// The ladder of the test above: core's symplectic steps keep the energy
// within the swing's 1.4e-4 (both orders), forward Euler grows it far
// beyond every bound.
TEST(ConformanceLadder, SecularEnergyChangeTellsSymplecticFromForwardEuler) {
  const Scenario s = scenario("paper");
  for (const CoreScheme& c : kFirstOrderSchemes) {
    const double change = core_secular_energy_change(c, s, s.dt);
    RecordProperty(c.name, fmt::format("{:.3e}", change));
    if (c.step == &explicit_euler_step) {
      EXPECT_GT(change, 0.05) << c.name;
    } else {
      EXPECT_LT(std::abs(change), 2e-4) << c.name;
    }
  }
}

}  // namespace
}  // namespace modalbench::conformance
