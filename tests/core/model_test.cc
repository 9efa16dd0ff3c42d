// Tests core/model: the equations of motion, their energy, and the
// linearised matrices of docs/model.md.
#include "core/model.h"
#include "tests/support.h"

#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/LU>

namespace modalbench {
namespace {

using testing::kDeg;
using testing::paper_with_bob;

const PlanarState kStates[] = {
    {0.0873, 0.02, 0.0, 0.0},
    {-0.4, 0.13, 1.7, -0.6},
    {1.05, -0.08, -2.2, 0.9},
    {2.9, 0.3, 0.4, 0.05},
};

TEST(ModelTest, PivotInertiaAddsTheSphereAboutItsCentre) {
  const Parameters p = paper_with_bob();
  EXPECT_DOUBLE_EQ(bob_inertia_cm(p), 1.6e-4);  // docs/model.md
  EXPECT_DOUBLE_EQ(pivot_inertia(p), 4.0 * 0.16 + 1.6e-4);
  EXPECT_DOUBLE_EQ(pivot_inertia(Parameters{}), 0.64);  // point mass: m1 L^2
}

TEST(ModelTest, MatricesOfThePaper) {
  const Parameters p;
  const Eigen::Matrix2d m = mass_matrix(p);
  const Eigen::Matrix2d k = stiffness_matrix(p);
  EXPECT_DOUBLE_EQ(m(0, 0), 0.64);
  EXPECT_DOUBLE_EQ(m(1, 1), 6.0);
  EXPECT_EQ(m(0, 1), 0.0);
  EXPECT_EQ(m(1, 0), 0.0);
  EXPECT_NEAR(k(0, 0), 4.0 * 9.81 * 0.4 + 100.0 * 0.04, 1e-12);
  EXPECT_DOUBLE_EQ(k(0, 1), -20.0);
  EXPECT_DOUBLE_EQ(k(1, 0), -20.0);
  EXPECT_DOUBLE_EQ(k(1, 1), 100.0);
}

TEST(ModelTest, EquilibriumAtRestHasNoAccelerationAndNoEnergy) {
  const Parameters p = paper_with_bob();
  const Accelerations a = accelerations(p, 0.0, 0.0);
  EXPECT_EQ(a.theta, 0.0);
  EXPECT_EQ(a.x, 0.0);
  EXPECT_EQ(energy(p, PlanarState{}), 0.0);
}

// Positive theta swings the bob towards +x, and the spring pulls the cart
// after it: a stretched spring (x < a sin theta) accelerates the cart to +x.
TEST(ModelTest, SignConventionOfTheSpring) {
  const Parameters p = paper_with_bob();
  const Accelerations a = accelerations(p, 0.1, 0.0);
  EXPECT_GT(a.x, 0.0);
  EXPECT_LT(a.theta, 0.0);                            // gravity and spring both pull the bob back
  EXPECT_GT(accelerations(p, 0.0, 0.05).theta, 0.0);  // the cart at +x pulls the bob
}

// dE/dt along the equations of motion is zero: catches a sign or a factor
// that differs between the equations and the energy.
TEST(ModelTest, EnergyIsConservedByTheEquationsOfMotion) {
  const Parameters p = paper_with_bob();
  for (const PlanarState& s : kStates) {
    const PlanarState f = derivative(p, s, 0.0);
    const double h = 1e-6;
    auto shifted = [&](double sign) {
      return PlanarState{s.theta + sign * h * f.theta, s.x + sign * h * f.x,
                         s.thetadot + sign * h * f.thetadot, s.xdot + sign * h * f.xdot};
    };
    const double rate = (energy(p, shifted(1)) - energy(p, shifted(-1))) / (2 * h);
    EXPECT_NEAR(rate, 0.0, 1e-8 * (1.0 + energy(p, s))) << "theta = " << s.theta;
  }
}

TEST(ModelTest, JerkIsTheTimeDerivativeOfTheAccelerations) {
  const Parameters p = paper_with_bob();
  for (const PlanarState& s : kStates) {
    const PlanarState f = derivative(p, s, 0.0);
    const double h = 1e-6;
    const Accelerations plus = accelerations(p, s.theta + h * f.theta, s.x + h * f.x);
    const Accelerations minus = accelerations(p, s.theta - h * f.theta, s.x - h * f.x);
    const Accelerations j = jerk(p, s, 0.0);
    EXPECT_NEAR(j.theta, (plus.theta - minus.theta) / (2 * h), 1e-6);
    EXPECT_NEAR(j.x, (plus.x - minus.x) / (2 * h), 1e-6);
  }
}

TEST(ModelTest, LinearisesToMinusMInverseK) {
  const Parameters p = paper_with_bob();
  const Eigen::Matrix2d a = -mass_matrix(p).inverse() * stiffness_matrix(p);
  const double eps = 1e-7;
  const Eigen::Vector2d q(0.6, -0.3);
  const Accelerations acc = accelerations(p, eps * q(0), eps * q(1));
  const Eigen::Vector2d expected = a * q;
  EXPECT_NEAR(acc.theta / eps, expected(0), 1e-6);
  EXPECT_NEAR(acc.x / eps, expected(1), 1e-6);
}

// Guards the 2 sin^2(theta/2) form: 1 - cos(theta) leaves about 4 digits at
// theta = 1e-6 rad.
TEST(ModelTest, PotentialEnergyKeepsItsDigitsAtTinyAngles) {
  Parameters p = paper_with_bob();
  p.k = 0.0;
  const double theta = 1e-6;
  const double exact = p.m1 * p.g * p.L * 2.0 * std::pow(std::sin(theta / 2), 2);
  EXPECT_NEAR(potential_energy(p, PlanarState{theta, 0, 0, 0}) / exact, 1.0, 1e-14);
  EXPECT_NEAR(
      potential_energy(p, PlanarState{theta, 0, 0, 0}) / (0.5 * p.m1 * p.g * p.L * theta * theta),
      1.0, 1e-12);
}

TEST(ModelTest, KineticEnergyUsesThePivotInertia) {
  const Parameters p = paper_with_bob();
  EXPECT_DOUBLE_EQ(kinetic_energy(p, PlanarState{0, 0, 2.0, 0}), 0.5 * pivot_inertia(p) * 4.0);
  EXPECT_DOUBLE_EQ(kinetic_energy(p, PlanarState{0, 0, 0, 3.0}), 0.5 * 6.0 * 9.0);
}

}  // namespace
}  // namespace modalbench
