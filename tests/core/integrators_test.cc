// Tests core/integrators: the fixed-step schemes have their orders against
// the nonlinear reference, both semi-implicit Eulers keep the energy bounded,
// and the positions-first one is the adjoint of the velocities-first one.
#include "core/integrators.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "core/reference.h"
#include "tests/support.h"

namespace modalbench {
namespace {

using testing::kDeg;
using testing::paper_with_bob;

template <typename Step>
double final_theta_error(Step step, double dt, double span, const NonlinearReference& ref) {
  const Parameters& p = ref.parameters();
  PlanarState s = ref.state(0.0);
  const auto n = std::lround(span / dt);
  for (long i = 0; i < n; ++i) s = step(p, s, dt, static_cast<double>(i) * dt);
  return std::abs(s.theta - ref.state(static_cast<double>(n) * dt).theta());
}

// log2 of the final theta error at 2 dt over that at dt, over 2 s of paper.
template <typename Step>
double observed_order(Step step, double dt) {
  const NonlinearReference ref(paper_with_bob(), {5 * kDeg, 0.02, 0, 0}, 2.0);
  return std::log2(final_theta_error(step, 2 * dt, 2.0, ref) /
                   final_theta_error(step, dt, 2.0, ref));
}

TEST(IntegratorsTest, Rk4IsFourthOrder) { EXPECT_NEAR(observed_order(rk4_step, 2e-3), 4.0, 0.2); }

TEST(IntegratorsTest, SemiImplicitEulerIsFirstOrder) {
  EXPECT_NEAR(observed_order(semi_implicit_euler_step, 1e-3), 1.0, 0.2);
}

// Symplectic: over 100 s at dt 1e-3 the energy error of `step` oscillates
// at O(dt) without drifting (the last 90 s no worse than twice the first 10).
template <typename Step>
void expect_energy_bounded(Step step) {
  const Parameters p = paper_with_bob();
  PlanarState s{5 * kDeg, 0.02, 0, 0};
  const double e0 = energy(p, s);
  double worst_first = 0.0;
  double worst_last = 0.0;
  for (int i = 0; i < 100000; ++i) {
    s = step(p, s, 1e-3);
    const double err = std::abs(energy(p, s) - e0) / e0;
    (i < 10000 ? worst_first : worst_last) = std::max(i < 10000 ? worst_first : worst_last, err);
  }
  EXPECT_LT(worst_first, 5e-3);
  EXPECT_LT(worst_last, 2 * worst_first);
}

TEST(IntegratorsTest, SemiImplicitEulerEnergyStaysBounded) {
  expect_energy_bounded([](const Parameters& p, const PlanarState& s, double h) {
    return semi_implicit_euler_step(p, s, h);
  });
}

TEST(IntegratorsTest, PositionsFirstSemiImplicitEulerIsFirstOrder) {
  EXPECT_NEAR(observed_order(semi_implicit_euler_positions_first_step, 1e-3), 1.0, 0.2);
}

// The step by hand: positions from the starting velocities, then the
// velocities from the accelerations of the new positions, the damping of the
// starting velocities and the forcing at t + h.
TEST(IntegratorsTest, PositionsFirstSemiImplicitEulerMovesThePositionsFirst) {
  Parameters p = paper_with_bob();
  p.c_theta = 0.1;
  p.c_x = 1.0;
  p.F0 = 1.0;
  p.T0 = 0.2;
  p.Omega = 4.5;
  const PlanarState s{0.1, 0.02, 0.5, -0.3};
  const double h = 1e-2;
  const double t = 0.3;
  const PlanarState q = semi_implicit_euler_positions_first_step(p, s, h, t);
  EXPECT_EQ(q.theta, s.theta + h * s.thetadot);
  EXPECT_EQ(q.x, s.x + h * s.xdot);
  const Accelerations a = accelerations(p, {q.theta, q.x, s.thetadot, s.xdot}, t + h);
  EXPECT_EQ(q.thetadot, s.thetadot + h * a.theta);
  EXPECT_EQ(q.xdot, s.xdot + h * a.x);
  // Not the velocities-first step, nor the same with the forcing at t.
  const PlanarState v = semi_implicit_euler_step(p, s, h, t);
  EXPECT_GT(std::abs(v.thetadot - q.thetadot), 1e-4);
  const PlanarState early = semi_implicit_euler_positions_first_step(p, s, h, t - h);
  EXPECT_GT(std::abs(early.xdot - q.xdot), 1e-5);
}

// Undamped, the positions-first step is the adjoint of the velocities-first
// one: the velocities-first step of -h from time t + h undoes it (to
// round-off), forcing included, which pins the forcing's time at t + h.
TEST(IntegratorsTest, PositionsFirstIsTheAdjointOfVelocitiesFirst) {
  Parameters p = paper_with_bob();
  p.F0 = 1.0;
  p.T0 = 0.2;
  p.Omega = 4.5;
  const PlanarState s{0.1, 0.02, 0.5, -0.3};
  const double h = 1e-2;
  const double t = 0.3;
  const PlanarState there = semi_implicit_euler_positions_first_step(p, s, h, t);
  const PlanarState back = semi_implicit_euler_step(p, there, -h, t + h);
  EXPECT_NEAR(back.theta, s.theta, 1e-15);
  EXPECT_NEAR(back.x, s.x, 1e-15);
  EXPECT_NEAR(back.thetadot, s.thetadot, 1e-14);
  EXPECT_NEAR(back.xdot, s.xdot, 1e-14);
}

TEST(IntegratorsTest, PositionsFirstSemiImplicitEulerEnergyStaysBounded) {
  expect_energy_bounded([](const Parameters& p, const PlanarState& s, double h) {
    return semi_implicit_euler_positions_first_step(p, s, h);
  });
}

}  // namespace
}  // namespace modalbench
