// The stability search on core's own schemes against the theory
// (bench/stability/stability.cc; docs/model.md, section 9): the growth test,
// the bracketing and bisection, and the boundary formulas.
#include "bench/stability/stability.h"

#include <cmath>
#include <complex>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "core/integrators.h"
#include "core/modal.h"
#include "scenarios/scenario.h"

namespace modalbench::stability {
namespace {

double omega_2(const Scenario& s) { return solve_damped_modes(s.parameters).omega(1); }

// The search of a core scheme on a built-in scenario, trials in this process.
SearchResult search_core(const Scenario& s, CoreStep step, const SearchSettings& settings = {}) {
  const StepperFactory factory = core_stepper(step);
  const Scenario linear = scaled(s, settings.amplitude_scale);
  return search(
      s, [&](double dt) { return run_trial(linear, factory, dt, settings.max_steps); }, settings);
}

// omega_2 dt_max, and the bracket within the tolerance around it.
double found_omega_dt(const Scenario& s, const SearchResult& r) {
  EXPECT_EQ(r.status, SearchStatus::kFound);
  if (!r.dt_max || !r.dt_unstable) return std::nan("");
  EXPECT_LE(*r.dt_unstable / *r.dt_max, 1.01 + 1e-12);
  EXPECT_GT(*r.dt_unstable, *r.dt_max);
  return omega_2(s) * *r.dt_max;
}

TEST(StabilitySearchTest, SemiImplicitEulerUndampedAtTwo) {
  for (const char* name : {"paper", "stiff"}) {
    const Scenario s = find_scenario(name);
    const double w = found_omega_dt(s, search_core(s, &semi_implicit_euler_step));
    EXPECT_NEAR(w / 2.0, 1.0, 0.01) << name << ": omega_2 dt_max " << w;
  }
}

TEST(StabilitySearchTest, RungeKutta4UndampedAtTwoSqrtTwo) {
  for (const char* name : {"paper", "stiff"}) {
    const Scenario s = find_scenario(name);
    const double w = found_omega_dt(s, search_core(s, &rk4_step));
    EXPECT_NEAR(w / (2.0 * std::sqrt(2.0)), 1.0, 0.01) << name << ": omega_2 dt_max " << w;
  }
}

// On `damped` the two damping schemes part: 2 zeta +- 2 sqrt(zeta^2 + 1)
// with zeta_2 = 0.0132, 2.6 % apart; each search finds its own to 1 %.
TEST(StabilitySearchTest, DampedSemiImplicitEulerFollowsEachDampingFormula) {
  const Scenario s = find_scenario("damped");
  const double zeta = solve_damped_modes(s.parameters).damping_ratio(1);
  const double implicit = semi_implicit_euler_boundary(zeta, DampingScheme::kImplicit);
  const double explicit_ = semi_implicit_euler_boundary(zeta, DampingScheme::kExplicit);
  EXPECT_NEAR(implicit, 2.0265, 1e-4);
  EXPECT_NEAR(explicit_, 1.9738, 1e-4);
  const double wi = found_omega_dt(s, search_core(s, &semi_implicit_euler_implicit_damping_step));
  const double we = found_omega_dt(s, search_core(s, &semi_implicit_euler_step));
  EXPECT_NEAR(wi / implicit, 1.0, 0.01) << wi;
  EXPECT_NEAR(we / explicit_, 1.0, 0.01) << we;
  EXPECT_GT(wi, we * 1.015);  // the implicit damping's larger step is measured, not assumed
}

// Forward Euler gains amplitude at every step of an undamped system: no dt
// is stable, down to the smallest the search tries.
TEST(StabilitySearchTest, ExplicitEulerUndampedIsUnstableEverywhere) {
  const Scenario s = find_scenario("paper");
  const SearchResult r = search_core(s, &explicit_euler_step);
  EXPECT_EQ(r.status, SearchStatus::kUnstableEverywhere);
  EXPECT_FALSE(r.dt_max);
  ASSERT_TRUE(r.dt_unstable);
  EXPECT_GE(r.trials.size(), 3u);
  for (const Trial& t : r.trials) EXPECT_FALSE(is_stable(t.outcome)) << t.dt;
  // The smallest step tried is the lower limit, duration / max_steps.
  EXPECT_NEAR(*r.dt_unstable, s.duration / 2e5, 1e-12);
}

// The damping makes forward Euler stable below omega h = 2 zeta (each
// eigenvalue's |1 + lambda h| = 1): the theory's boundary, found to 1 %.
TEST(StabilitySearchTest, ExplicitEulerDampedAtTwoZeta) {
  const Scenario s = find_scenario("damped");
  Variant v{"explicit-euler", "", 1, Scheme::kExplicitRungeKutta};
  const Theory t = theory(v, s.parameters);
  ASSERT_TRUE(t.omega_dt);
  const double zeta = solve_damped_modes(s.parameters).damping_ratio(1);
  EXPECT_NEAR(*t.omega_dt, 2.0 * zeta, 1e-6);
  const double w = found_omega_dt(s, search_core(s, &explicit_euler_step));
  EXPECT_NEAR(w / *t.omega_dt, 1.0, 0.01) << w;
}

// The growth test reads growth, not size: semi-implicit Euler at omega h =
// 1.99 swings its energy by (1 + wh/2) / (1 - wh/2), about 400, from step to
// step, without growing; at 2.01 it grows.
TEST(StabilityGrowthTest, StableSwingIsNotGrowth) {
  const Scenario s = scaled(find_scenario("paper"), kLinearScale);
  const double w2 = omega_2(s);
  const Trial stable = run_trial(s, core_stepper(&semi_implicit_euler_step), 1.99 / w2, 2'000'000);
  EXPECT_EQ(stable.outcome, Outcome::kStable);
  EXPECT_LT(std::abs(stable.growth.run_growth - 1.0), 1e-5);
  const Trial unstable =
      run_trial(s, core_stepper(&semi_implicit_euler_step), 2.01 / w2, 2'000'000);
  EXPECT_EQ(unstable.outcome, Outcome::kGrowing);
  EXPECT_GT(unstable.growth.run_growth, 10.0);
}

TEST(StabilityGrowthTest, RungeKuttaDampingIsDecayNotGrowth) {
  const Scenario s = scaled(find_scenario("paper"), kLinearScale);
  const Trial t = run_trial(s, core_stepper(&rk4_step), 2.7 / omega_2(s), 2'000'000);
  EXPECT_EQ(t.outcome, Outcome::kStable);
  EXPECT_LT(t.growth.run_growth, 0.9);  // RK4's numerical damping at large steps
}

TEST(StabilityGrowthTest, DivergenceIsUnstable) {
  const Scenario s = scaled(find_scenario("paper"), kLinearScale);
  const Trial t =
      run_trial(s, core_stepper(&semi_implicit_euler_step), 3.5 / omega_2(s), 2'000'000);
  EXPECT_EQ(t.outcome, Outcome::kDiverged);
  EXPECT_LT(t.steps, s.steps(3.5 / omega_2(s)));
  EXPECT_FALSE(t.message.empty());
}

// The one-mode amplification matrices (x, v) of semi-implicit Euler with
// the damping explicit and implicit have spectral radius 1 at the formulas'
// omega h, below it inside and beyond it outside: the derivation checked
// numerically, at several damping ratios.
TEST(StabilityTheoryTest, OneModeAmplificationMatricesCrossOneAtTheFormulas) {
  auto radius = [](double zeta, double wh, DampingScheme d) {
    const double w = 1.0, h = wh;
    Eigen::Matrix2d a;
    if (d == DampingScheme::kExplicit) {
      // v' = v + h (-w^2 x - 2 zeta w v); x' = x + h v'
      a << 1 - w * w * h * h, h * (1 - 2 * zeta * w * h), -w * w * h, 1 - 2 * zeta * w * h;
    } else {
      // v' = (v - h w^2 x) / (1 + 2 zeta w h); x' = x + h v'
      const double den = 1 + 2 * zeta * w * h;
      a << 1 - w * w * h * h / den, h / den, -w * w * h / den, 1 / den;
    }
    return a.eigenvalues().cwiseAbs().maxCoeff();
  };
  for (double zeta : {0.0, 0.0132, 0.1, 0.5}) {
    for (DampingScheme d : {DampingScheme::kExplicit, DampingScheme::kImplicit}) {
      const double b = semi_implicit_euler_boundary(zeta, d);
      EXPECT_LE(radius(zeta, b * 0.999, d), 1.0 + 1e-9) << zeta;
      EXPECT_GT(radius(zeta, b * 1.001, d), 1.0) << zeta;
    }
  }
  EXPECT_DOUBLE_EQ(semi_implicit_euler_boundary(0.0, DampingScheme::kExplicit), 2.0);
  EXPECT_DOUBLE_EQ(semi_implicit_euler_boundary(0.0, DampingScheme::kImplicit), 2.0);
}

TEST(StabilityTheoryTest, RungeKuttaBoundariesOnTheImaginaryAxis) {
  const std::complex<double> i(0.0, 1.0);
  EXPECT_NEAR(runge_kutta_boundary(4, i), 2.0 * std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(runge_kutta_boundary(3, i), std::sqrt(3.0), 1e-9);
  EXPECT_EQ(runge_kutta_boundary(2, i), 0.0);  // |R| > 1 at every step
  EXPECT_EQ(runge_kutta_boundary(1, i), 0.0);
}

TEST(StabilityTheoryTest, VariantsTheory) {
  const Scenario paper = find_scenario("paper");
  const Variant sie{"e", "", 1, Scheme::kSemiImplicitEuler};
  const Variant rk4{"r", "", 4, Scheme::kExplicitRungeKutta};
  const Variant other{"o", "", 4};
  EXPECT_NEAR(*theory(sie, paper.parameters).omega_dt, 2.0, 1e-12);
  EXPECT_NEAR(*theory(rk4, paper.parameters).omega_dt, 2.0 * std::sqrt(2.0), 1e-9);
  EXPECT_FALSE(theory(other, paper.parameters).omega_dt);
}

// A trial that crashed or failed: a crash is unstable at that dt; a failure
// stops the search with no verdict.
TEST(StabilitySearchTest, CrashesAreUnstableAndFailuresStopTheSearch) {
  const Scenario s = find_scenario("paper");
  const double boundary = 0.1;  // a synthetic engine that crashes above 0.1 s
  const SearchResult r = search(s, [&](double dt) {
    Trial t;
    t.dt = dt;
    t.outcome = dt > boundary ? Outcome::kCrashed : Outcome::kStable;
    return t;
  });
  EXPECT_EQ(r.status, SearchStatus::kFound);
  ASSERT_TRUE(r.dt_max);
  EXPECT_LE(*r.dt_max, boundary);
  EXPECT_GT(*r.dt_max, boundary / 1.01);
  const SearchResult f = search(s, [&](double dt) {
    Trial t;
    t.dt = dt;
    t.outcome = dt > 0.01 ? Outcome::kFailed : Outcome::kStable;
    return t;
  });
  EXPECT_EQ(f.status, SearchStatus::kFailed);
  EXPECT_FALSE(f.dt_max);
}

// A scheme stable at every dt up to duration / min_steps says so.
TEST(StabilitySearchTest, StableUpToTheCap) {
  const Scenario s = find_scenario("paper");
  const SearchResult r = search(s, [&](double dt) {
    Trial t;
    t.dt = dt;
    t.outcome = Outcome::kStable;
    return t;
  });
  EXPECT_EQ(r.status, SearchStatus::kStableAtCap);
  ASSERT_TRUE(r.dt_max);
  EXPECT_DOUBLE_EQ(*r.dt_max, s.duration / 10.0);
}

}  // namespace
}  // namespace modalbench::stability
