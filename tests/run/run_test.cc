// The harness's run against a stand-in engine (core's own RK4 behind the
// adapter interface), so that what run() does with the references is tested
// apart from any real engine: the shared references serve an engine whose
// clock is k dt as they are, and one whose clock sums dt (and so drifts by
// round-off) resampled, without integrating the reference again; either way
// the result is what run() gives when it builds its own.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "bench/run/run.h"
#include "core/integrators.h"
#include "scenarios/scenario.h"

namespace modalbench {
namespace {

// Core's RK4 step, with the clock as the engine keeps it.
class StandIn final : public Simulation {
 public:
  StandIn(const Parameters& p, double dt, bool summed_clock)
      : p_(p), dt_(dt), summed_clock_(summed_clock) {}
  void set_state(const State& state) override {
    const PlanarState s = planar_state(state);
    s_ = s;
    steps_ = 0;
    clock_ = 0.0;
  }
  void step() override {
    s_ = rk4_step(p_, s_, dt_);
    ++steps_;
    clock_ += dt_;
  }
  State state() const override { return s_; }
  void engine_steps(std::int64_t n) override {
    for (std::int64_t i = 0; i < n; ++i) step();
  }
  double time() const override {
    return summed_clock_ ? clock_ : static_cast<double>(steps_) * dt_;
  }

 private:
  Parameters p_;
  double dt_;
  bool summed_clock_;
  PlanarState s_{};
  std::int64_t steps_ = 0;
  double clock_ = 0.0;
};

template <bool kSummedClock>
BuildResult build_stand_in(const Scenario& s, const Variant&, double dt, const EngineOptions&) {
  return {std::make_unique<StandIn>(s.parameters, dt, kSummedClock), "", {}};
}

constexpr std::array<Variant, 1> kVariants{{{"rk4", "core's RK4", 4}}};
std::string stand_in_version() { return "stand-in"; }
const Engine kNominalClock{"nominal-clock", "k dt", kVariants, &build_stand_in<false>,
                           &stand_in_version};
const Engine kSummedClock{"summed-clock", "sums dt", kVariants, &build_stand_in<true>,
                          &stand_in_version};

// a and b agree to `relative` of the largest of b's parts, each part. The
// reference's velocities are the derivatives of its position interpolants,
// whose evaluation rounds to ~4e-14 of the state (measured at 3.8e-14): 1e-13
// is that round-off, five orders below a first-order shift's size here.
void expect_same_state(const PlanarState& a, const PlanarState& b, double relative) {
  const double scale =
      std::max({std::abs(b.theta), std::abs(b.x), std::abs(b.thetadot), std::abs(b.xdot), 1e-300});
  EXPECT_NEAR(a.theta, b.theta, relative * scale);
  EXPECT_NEAR(a.x, b.x, relative * scale);
  EXPECT_NEAR(a.thetadot, b.thetadot, relative * scale);
  EXPECT_NEAR(a.xdot, b.xdot, relative * scale);
}

Scenario scenario() {
  Scenario s = find_scenario("paper");
  s.duration = 2.0;
  return s;
}

TEST(RunReferencesTest, TheNominalReferenceReachesOneStepBeyondTheLast) {
  const Scenario s = scenario();
  const double dt = 1e-3;
  const auto refs = References::make(s, dt);
  ASSERT_EQ(refs->times.size(), static_cast<std::size_t>(s.steps(dt)) + 1);
  for (std::size_t k = 0; k < refs->times.size(); ++k) {
    ASSERT_EQ(refs->times[k], static_cast<double>(k) * dt);
  }
  EXPECT_EQ(refs->reference.t_end(), static_cast<double>(s.steps(dt) + 1) * dt);
}

TEST(RunReferencesTest, ANominalClockIsComparedWithTheSharedReferencesThemselves) {
  const Scenario s = scenario();
  const RunSettings settings{1e-3, {}, References::make(s, 1e-3)};
  const RunResult r = run({&kNominalClock, kVariants.data()}, s, settings);
  EXPECT_EQ(r.references, settings.references);  // the same object, not a copy
}

// Summing 1e-3 two thousand times is not 2 s exactly: the clock drifts, and
// the engine is compared with the same reference at its own times.
TEST(RunReferencesTest, ASummedClockIsComparedWithTheSharedReferenceAtItsOwnTimes) {
  const Scenario s = scenario();
  const RunSettings settings{1e-3, {}, References::make(s, 1e-3)};
  const RunResult shared = run({&kSummedClock, kVariants.data()}, s, settings);
  ASSERT_NE(shared.trajectory.t, settings.references->times) << "the clock did not drift";
  ASSERT_NE(shared.references, settings.references);
  EXPECT_EQ(shared.references->times, shared.trajectory.t);
  // Nothing integrated again: the reference's nodes are the shared ones.
  EXPECT_EQ(shared.references->reference.steps(), settings.references->reference.steps());
  EXPECT_EQ(shared.references->reference.t_end(), settings.references->reference.t_end());
  for (std::size_t k = 0; k < shared.trajectory.t.size(); k += 97) {
    expect_same_state(shared.reference().q[k],
                      settings.references->reference.state(shared.trajectory.t[k]), 1e-13);
  }

  // run() without references builds the same ones: the same result.
  const RunResult alone = run({&kSummedClock, kVariants.data()}, s, {1e-3, {}, nullptr});
  EXPECT_EQ(alone.references->reference_samples.q, shared.references->reference_samples.q);
  EXPECT_EQ(alone.references->linear_samples.q, shared.references->linear_samples.q);
  EXPECT_EQ(alone.vs_nonlinear.rms, shared.vs_nonlinear.rms);
  EXPECT_EQ(alone.vs_linear.rms, shared.vs_linear.rms);
  EXPECT_EQ(alone.reference_fit.omega, shared.reference_fit.omega);
  EXPECT_EQ(alone.measured.omega, shared.measured.omega);
}

// A shift small enough is taken along each sample's derivative, a larger one
// by evaluating the reference and the solution there: both give what
// evaluating gives, to round-off, on a damped and forced scenario (every
// term of both derivatives), and the first-order step is not a copy (a
// sample left unmoved by 1e-9 s would be off by ~6e-9 of its size).
TEST(RunReferencesTest, ResamplingAtShiftedTimesIsTheReferenceThere) {
  Scenario s = find_scenario("forced");
  s.duration = 3.0;
  const auto refs = References::make(s, 1e-3);
  for (const double shift : {5e-10, -5e-10, 1e-6}) {
    std::vector<double> times = refs->times;
    for (std::size_t k = 1; k < times.size(); ++k) times[k] += shift * static_cast<double>(k % 3);
    const auto moved = refs->resampled(times);
    ASSERT_EQ(moved->times, times);
    for (std::size_t k = 0; k < times.size(); k += 89) {
      SCOPED_TRACE(::testing::Message() << "shift " << shift << ", t = " << times[k]);
      expect_same_state(moved->reference_samples.q[k], refs->reference.state(times[k]), 1e-13);
      expect_same_state(moved->linear_samples.q[k], refs->linear.state(times[k]), 1e-13);
      if (k % 3 != 0) {
        EXPECT_NE(moved->reference_samples.q[k], refs->reference_samples.q[k]);
      }
    }
  }
}

}  // namespace
}  // namespace modalbench
