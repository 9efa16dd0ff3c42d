// What the conformance suite's files share (conformance_test.cc and the
// conformance_*_test.cc beside it): the fixture every registered variant is
// run through, and the helpers its tests build and run variants with.
#pragma once

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <memory>
#include <ostream>
#include <span>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "bench/run/run.h"
#include "engines/engine.h"
#include "scenarios/scenario.h"

namespace modalbench {

// Names a case by its variant in GoogleTest's messages (found through ADL).
inline void PrintTo(const EngineVariant& ev, std::ostream* os) { *os << ev.full_name(); }

namespace conformance {

// One fixture for every file of the suite (in a named namespace: GoogleTest
// requires one type per parameterised suite), instantiated once, over every
// registered variant, in conformance_test.cc.
class ConformanceTest : public ::testing::TestWithParam<EngineVariant> {};

// Skips an accuracy check of a variant that declares it changes the system
// (VariantChecks::model_deviation), saying how.
#define MODALBENCH_SKIP_IF_DEVIATES(ev)              \
  if (!(ev).variant->checks.model_deviation.empty()) \
  GTEST_SKIP() << (ev).full_name()                   \
               << " changes the system: " << (ev).variant->checks.model_deviation

inline Scenario scenario(const std::string& name, std::initializer_list<Override> overrides = {}) {
  return find_scenario(name, std::span<const Override>(overrides.begin(), overrides.size()));
}

inline std::unique_ptr<Simulation> build_or_fail(const EngineVariant& ev, const Scenario& s,
                                                 double dt) {
  BuildResult b = ev.engine->build(s, *ev.variant, dt, {});
  EXPECT_TRUE(b.simulation) << ev.full_name() << " refused '" << s.name << "': " << b.refusal;
  return std::move(b.simulation);
}

inline double rms_theta_error(const EngineVariant& ev, const Scenario& s, double dt) {
  RunSettings settings;
  settings.dt = dt;
  const RunResult r = run(ev, s, settings);
  EXPECT_FALSE(r.diverged) << ev.full_name() << " at dt " << dt;
  return r.vs_nonlinear.rms[0];
}

// The RMS error, relative to the reference's peak, that a correct adapter
// stays under at step dt. Fixed step: 2 (omega_2 dt)^order, with a floor of
// 1e-11 for round-off over 2e4 steps. The factor 2 is measured: at dt 1e-4
// over 2 s of `paper`, MuJoCo's and Simbody's semi-implicit Euler reach
// 1.1e-4 of the peak, Simbody's explicit Euler 6.6e-4 (its amplitude grows),
// against (omega_2 dt) = 6.0e-4; MuJoCo's RK4 3.0e-13. Under accuracy
// control: 1e3 times the accuracy (Simbody's RKM at 1e-8: 1.3e-6 over 2 s,
// its accuracy being a local, per-step one).
inline double error_bound(const Variant& v, double omega_dt) {
  if (v.accuracy > 0.0) return 1e3 * v.accuracy;
  return std::max(1e-11, 2 * std::pow(omega_dt, v.order));
}

}  // namespace conformance
}  // namespace modalbench
