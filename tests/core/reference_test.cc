// Tests core/reference: the nonlinear reference conserves energy, agrees with
// an independent integration between its nodes, and reduces to the
// eigen-solution at tiny amplitude.
#include "core/reference.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>
#include <boost/numeric/odeint.hpp>

#include "core/modal.h"
#include "tests/support.h"

namespace modalbench {
namespace {

using testing::kDeg;
using testing::paper_with_bob;

double max_energy_error_at(const NonlinearReference& ref, const PlanarState& s0, int samples) {
  const Parameters& p = ref.parameters();
  const double e0 = energy(p, s0);
  double worst = 0.0;
  for (int i = 0; i <= samples; ++i) {
    // Off-node times: an irrational fraction of the span.
    const double t = std::fmod(i * std::numbers::sqrt2 * 7.123, ref.t_end());
    worst = std::max(worst, std::abs(energy(p, ref.state(t)) - e0) / e0);
  }
  return worst;
}

struct Case {
  const char* name;
  PlanarState s0;
};

class ReferenceEnergyTest : public ::testing::TestWithParam<Case> {};

// docs/model.md: relative energy error below 1e-10 over the horizon (100 s here,
// ten times the scenarios' duration), at the nodes and between them.
TEST_P(ReferenceEnergyTest, ConservesEnergyOver100Seconds) {
  const PlanarState s0 = GetParam().s0;
  const NonlinearReference ref(paper_with_bob(), s0, 100.0);
  EXPECT_LT(ref.max_relative_energy_error(), 1e-10);
  EXPECT_LT(max_energy_error_at(ref, s0, 20000), 1e-10);
  EXPECT_GT(ref.steps(), 100u);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ReferenceEnergyTest,
                         ::testing::Values(Case{"paper", {5 * kDeg, 0.02, 0, 0}},
                                           Case{"large_amplitude", {60 * kDeg, 0.0, 0, 0}},
                                           Case{"moving", {-10 * kDeg, 0.05, 1.0, -0.3}}),
                         [](const auto& test) { return test.param.name; });

TEST(ReferenceTest, StiffSpringConservesEnergy) {
  Parameters p = paper_with_bob();
  p.k = 1e4;
  const PlanarState s0{5 * kDeg, 0.02, 0, 0};
  const NonlinearReference ref(p, s0, 10.0);
  EXPECT_LT(ref.max_relative_energy_error(), 1e-10);
  EXPECT_LT(max_energy_error_at(ref, s0, 5000), 1e-10);
}

// Between nodes, the interpolant agrees with the same equations integrated
// independently (Bulirsch-Stoer, straight to each time).
TEST(ReferenceTest, DenseOutputMatchesAnIndependentIntegration) {
  namespace odeint = boost::numeric::odeint;
  using V = std::array<double, 4>;
  const Parameters p = paper_with_bob();
  const PlanarState s0{60 * kDeg, 0.01, 0.2, 0.0};
  const NonlinearReference ref(p, s0, 10.0);

  std::vector<double> times;
  for (int i = 0; i <= 997; ++i) times.push_back(10.0 * i / 997.0);
  std::vector<PlanarState> independent;
  auto system = [&p](const V& y, V& dydt, double t) {
    const PlanarState d = derivative(p, PlanarState{y[0], y[1], y[2], y[3]}, t);
    dydt = {d.theta, d.x, d.thetadot, d.xdot};
  };
  V y = {s0.theta, s0.x, s0.thetadot, s0.xdot};
  odeint::bulirsch_stoer<V> stepper(1e-15, 1e-15);
  odeint::integrate_times(stepper, system, y, times.begin(), times.end(), 1e-3,
                          [&](const V& v, double) {
                            independent.push_back({v[0], v[1], v[2], v[3]});
                          });
  ASSERT_EQ(independent.size(), times.size());
  for (std::size_t i = 0; i < times.size(); ++i) {
    const PlanarState r = ref.state(times[i]);
    ASSERT_NEAR(r.theta, independent[i].theta, 1e-11) << "t = " << times[i];
    ASSERT_NEAR(r.x, independent[i].x, 1e-11) << "t = " << times[i];
    ASSERT_NEAR(r.thetadot, independent[i].thetadot, 1e-10) << "t = " << times[i];
    ASSERT_NEAR(r.xdot, independent[i].xdot, 1e-10) << "t = " << times[i];
  }
}

// At 0.01 deg the nonlinear terms are ~1e-8 of the linear ones: the
// reference must match the eigen-solution to 1e-6 of the peak amplitude.
TEST(ReferenceTest, TinyAmplitudeMatchesTheEigenSolution) {
  const Parameters p = paper_with_bob();
  const double scale = 0.01 / 5.0;  // the paper's start, shrunk to 0.01 deg
  const PlanarState s0{0.01 * kDeg, 0.02 * scale, 0.0, 0.0};
  const NonlinearReference ref(p, s0, 10.0);
  const ModalResponse lin = linear_response(p, s0);
  std::array<double, 4> peak{}, worst{};
  for (int i = 0; i <= 10000; ++i) {
    const double t = i * 1e-3;
    const PlanarState r = ref.state(t);
    const PlanarState l = lin.state(t);
    const std::array<double, 4> rv{r.theta, r.x, r.thetadot, r.xdot};
    const std::array<double, 4> lv{l.theta, l.x, l.thetadot, l.xdot};
    for (std::size_t c = 0; c < 4; ++c) {
      peak[c] = std::max(peak[c], std::abs(lv[c]));
      worst[c] = std::max(worst[c], std::abs(rv[c] - lv[c]));
    }
  }
  for (std::size_t c = 0; c < 4; ++c) {
    EXPECT_LT(worst[c] / peak[c], 1e-6) << "coordinate " << c;
  }
}

// ... while at 60 deg the eigen-solution is far off (the reason for a
// nonlinear reference at all).
TEST(ReferenceTest, LargeAmplitudeDepartsFromTheEigenSolution) {
  const Parameters p = paper_with_bob();
  const PlanarState s0{60 * kDeg, 0.0, 0.0, 0.0};
  const NonlinearReference ref(p, s0, 10.0);
  const ModalResponse lin = linear_response(p, s0);
  double worst = 0.0;
  for (int i = 0; i <= 1000; ++i) {
    worst = std::max(worst, std::abs(ref.state(i * 1e-2).theta() - lin.state(i * 1e-2).theta()));
  }
  EXPECT_GT(worst, 0.3);  // rad
}

TEST(ReferenceTest, StartsExactlyAtTheInitialStateAndCoversTheSpan) {
  const PlanarState s0{5 * kDeg, 0.02, 0.1, -0.2};
  const NonlinearReference ref(paper_with_bob(), s0, 3.0);
  EXPECT_EQ(ref.state(0.0), State(s0));
  EXPECT_EQ(ref.t_end(), 3.0);
  EXPECT_NO_THROW(ref.state(3.0));
  EXPECT_THROW(ref.state(3.0 + 1e-9), std::out_of_range);
  EXPECT_THROW(ref.state(-1e-12), std::out_of_range);
  EXPECT_THROW(ref.state(std::nan("")), std::out_of_range);
}

TEST(ReferenceTest, AtRestStaysAtRest) {
  const NonlinearReference ref(paper_with_bob(), PlanarState{}, 5.0);
  EXPECT_EQ(ref.state(2.5), State(PlanarState{}));
  EXPECT_EQ(ref.max_relative_energy_error(), 0.0);
}

TEST(ReferenceTest, RejectsAnEndTimeThatIsNotPositive) {
  EXPECT_THROW(NonlinearReference(paper_with_bob(), PlanarState{}, 0.0), std::invalid_argument);
  EXPECT_THROW(NonlinearReference(paper_with_bob(), PlanarState{}, -1.0), std::invalid_argument);
  EXPECT_THROW(NonlinearReference(paper_with_bob(), PlanarState{}, INFINITY),
               std::invalid_argument);
}

// A tighter tolerance moves the trajectory by less than the default's error:
// the default is converged far below any engine's error.
TEST(ReferenceTest, DefaultToleranceIsConverged) {
  const Parameters p = paper_with_bob();
  const PlanarState s0{5 * kDeg, 0.02, 0, 0};
  const NonlinearReference standard(p, s0, 10.0);
  const NonlinearReference tight(p, s0, 10.0, {.tolerance = 1e-15});
  double worst = 0.0;
  for (int i = 0; i <= 1000; ++i) {
    worst =
        std::max(worst, std::abs(standard.state(i * 1e-2).theta() - tight.state(i * 1e-2).theta()));
  }
  EXPECT_LT(worst, 1e-11);
}

}  // namespace
}  // namespace modalbench
