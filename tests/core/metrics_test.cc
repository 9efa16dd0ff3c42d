// Tests core/metrics on hand-computed and synthetic inputs: errors, energy
// drift, and the modal frequency and growth-rate estimator.
#include "core/metrics.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "core/modal.h"
#include "tests/support.h"

namespace modalbench {
namespace {

using testing::kDeg;
using testing::paper_with_bob;

Trajectory constant(const PlanarState& s, int n) {
  Trajectory t;
  for (int i = 0; i < n; ++i) {
    t.t.push_back(i * 0.1);
    t.q.push_back(s);
  }
  return t;
}

TEST(MetricsTest, ErrorsOfAHandMadeTrajectory) {
  Trajectory ref = constant({0.0, 0.0, 0.0, 0.0}, 4);
  ref.q[0] = {2.0, 1.0, 0.0, -4.0};  // peaks: 2, 1, 0, 4
  Trajectory tr = ref;
  tr.q[1].q(0) += 3.0;
  tr.q[2].q(0) -= 4.0;
  tr.q[3].q(1) += 0.5;
  const ErrorStats e = trajectory_errors(tr, ref);
  EXPECT_DOUBLE_EQ(e.rms[0], std::sqrt((9.0 + 16.0) / 4.0));
  EXPECT_DOUBLE_EQ(e.max[0], 4.0);
  EXPECT_DOUBLE_EQ(e.peak[0], 2.0);
  EXPECT_DOUBLE_EQ(e.rms_normalized[0], e.rms[0] / 2.0);
  EXPECT_DOUBLE_EQ(e.max_normalized[0], 2.0);
  EXPECT_DOUBLE_EQ(e.rms[1], 0.25);
  EXPECT_DOUBLE_EQ(e.max[1], 0.5);
  EXPECT_EQ(e.rms[3], 0.0);
  // A coordinate the reference never moves has no normalised error.
  EXPECT_TRUE(std::isnan(e.rms_normalized[2]));
}

TEST(MetricsTest, IdenticalTrajectoriesHaveNoError) {
  const Trajectory t = constant({0.1, 0.2, 0.3, 0.4}, 10);
  const ErrorStats e = trajectory_errors(t, t);
  for (std::size_t c = 0; c < 4; ++c) {
    EXPECT_EQ(e.rms[c], 0.0);
    EXPECT_EQ(e.max[c], 0.0);
  }
}

TEST(MetricsTest, EnergyDriftIsRelativeToTheStart) {
  const Parameters p = paper_with_bob();
  Trajectory t = constant({0.0, 0.0, 1.0, 0.0}, 3);  // E = 1/2 I
  t.q[1].qdot(0) = std::sqrt(1.1);                   // +10 %
  t.q[2].qdot(0) = std::sqrt(0.95);                  // -5 %
  const EnergyDrift d = energy_drift(p, t);
  EXPECT_NEAR(d.max_abs, 0.1, 1e-14);
  EXPECT_NEAR(d.final_value, -0.05, 1e-14);
  EXPECT_EQ(energy_drift(p, constant({0.1, 0.0, 0.0, 0.0}, 5)).max_abs, 0.0);
}

Trajectory sampled(const ModalResponse& r, double dt, double span) {
  Trajectory t;
  const auto n = static_cast<int>(std::lround(span / dt));
  for (int i = 0; i <= n; ++i) {
    t.t.push_back(i * dt);
    t.q.push_back(r.state(i * dt));
  }
  return t;
}

// docs/model.md's estimator must resolve 1e-5 on a clean 10 s signal; it does far
// better.
TEST(MetricsTest, FitRecoversTheEigenFrequenciesOfTheLinearResponse) {
  const Parameters p = paper_with_bob();
  const ModalResponse r = linear_response(p, {5 * kDeg, 0.02, 0.0, 0.0});
  const ModalFit fit = fit_modes(r.modes, sampled(r, 1e-3, 10.0));
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(fit.omega(i) / r.modes.omega(i), 1.0, 1e-8) << "mode " << i + 1;
    EXPECT_NEAR(fit.amplitude(i) / r.amplitude(i), 1.0, 1e-8);
    EXPECT_NEAR(fit.growth_rate(i), 0.0, 1e-8);
  }
}

// Two modes at frequencies off the eigen-solution's (as a large amplitude
// shifts them), each with amplitude growth rate sigma.
// GCC 12 sees the State's small_vector move, inlined here, as reading past
// its inline buffer (it does not: the buffer holds the values).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-overread"
Trajectory synthetic(const ModalSolution& modes, const double (&w)[2], const double (&sigma)[2]) {
  Trajectory t;
  for (int k = 0; k <= 10000; ++k) {
    const double time = k * 1e-3;
    Eigen::Vector2d eta;
    for (int i = 0; i < 2; ++i) {
      eta(i) = 0.04 * std::exp(sigma[i] * time) * std::cos(w[i] * time + 0.3 * i);
    }
    const Eigen::Vector2d q = modes.shapes * eta;
    t.t.push_back(time);
    t.q.push_back(PlanarState{q(0), q(1), 0.0, 0.0});
  }
  return t;
}
#pragma GCC diagnostic pop

TEST(MetricsTest, FitFindsFrequenciesOffTheEigenSolution) {
  const ModalSolution modes = solve_modes(paper_with_bob());
  const double w[2] = {0.93 * modes.omega(0), 1.04 * modes.omega(1)};
  const ModalFit fit = fit_modes(modes, synthetic(modes, w, {0.0, 0.0}));
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(fit.omega(i) / w[i], 1.0, 1e-8) << "mode " << i + 1;
    EXPECT_NEAR(fit.growth_rate(i), 0.0, 1e-8) << "mode " << i + 1;
  }
}

TEST(MetricsTest, FitMeasuresGrowthAndDecay) {
  const ModalSolution modes = solve_modes(paper_with_bob());
  const double w[2] = {modes.omega(0), modes.omega(1)};
  const double sigma[2] = {-0.01, 0.03};
  const ModalFit fit = fit_modes(modes, synthetic(modes, w, sigma));
  for (int i = 0; i < 2; ++i) {
    // Fitted as a damped sinusoid: a fit of constant amplitude would be off
    // by 3e-4 in frequency at these rates.
    EXPECT_NEAR(fit.omega(i) / w[i], 1.0, 1e-9) << "mode " << i + 1;
    EXPECT_NEAR(fit.growth_rate(i) / sigma[i], 1.0, 1e-6) << "mode " << i + 1;
    EXPECT_NEAR(fit.amplitude(i) / (0.04 * std::exp(5.0 * sigma[i])), 1.0, 1e-6);  // at 5 s
  }
}

TEST(MetricsTest, AnAbsentModeHasNoFrequency) {
  const Parameters p = paper_with_bob();
  const ModalSolution modes = solve_modes(p);
  const double theta0 = 5 * kDeg;
  const ModalResponse r = linear_response(p, {theta0, modes.ratio(0) * theta0, 0.0, 0.0});
  const ModalFit fit = fit_modes(modes, sampled(r, 1e-3, 10.0));
  EXPECT_NEAR(fit.omega(0) / modes.omega(0), 1.0, 1e-8);
  EXPECT_TRUE(std::isnan(fit.omega(1)));
}

TEST(MetricsTest, TooShortATrajectoryHasNoFit) {
  const ModalFit fit = fit_modes(solve_modes(paper_with_bob()), constant({0.1, 0, 0, 0}, 5));
  EXPECT_TRUE(std::isnan(fit.omega(0)));
  EXPECT_TRUE(std::isnan(fit.omega(1)));
}

}  // namespace
}  // namespace modalbench
