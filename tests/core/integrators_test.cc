// Tests core/integrators: the fixed-step schemes have their orders against
// the nonlinear reference, and semi-implicit Euler keeps the energy bounded.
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
  State s = ref.state(0.0);
  const auto n = std::lround(span / dt);
  for (long i = 0; i < n; ++i) s = step(p, s, dt, static_cast<double>(i) * dt);
  return std::abs(s.theta - ref.state(static_cast<double>(n) * dt).theta);
}

TEST(IntegratorsTest, Rk4IsFourthOrder) {
  const NonlinearReference ref(paper_with_bob(), {5 * kDeg, 0.02, 0, 0}, 2.0);
  const double coarse = final_theta_error(rk4_step, 4e-3, 2.0, ref);
  const double fine = final_theta_error(rk4_step, 2e-3, 2.0, ref);
  EXPECT_NEAR(std::log2(coarse / fine), 4.0, 0.2);
}

TEST(IntegratorsTest, SemiImplicitEulerIsFirstOrder) {
  const NonlinearReference ref(paper_with_bob(), {5 * kDeg, 0.02, 0, 0}, 2.0);
  const double coarse = final_theta_error(semi_implicit_euler_step, 2e-3, 2.0, ref);
  const double fine = final_theta_error(semi_implicit_euler_step, 1e-3, 2.0, ref);
  EXPECT_NEAR(std::log2(coarse / fine), 1.0, 0.2);
}

// Symplectic: the energy error oscillates at O(dt) without drifting.
TEST(IntegratorsTest, SemiImplicitEulerEnergyStaysBounded) {
  const Parameters p = paper_with_bob();
  State s{5 * kDeg, 0.02, 0, 0};
  const double e0 = energy(p, s);
  double worst_first = 0.0;
  double worst_last = 0.0;
  for (int i = 0; i < 100000; ++i) {  // 100 s
    s = semi_implicit_euler_step(p, s, 1e-3);
    const double err = std::abs(energy(p, s) - e0) / e0;
    (i < 10000 ? worst_first : worst_last) = std::max(i < 10000 ? worst_first : worst_last, err);
  }
  EXPECT_LT(worst_first, 5e-3);
  EXPECT_LT(worst_last, 2 * worst_first);
}

}  // namespace
}  // namespace modalbench
