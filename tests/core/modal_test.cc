// Tests core/modal: the eigen-solution against docs/model.md's reference
// numbers and against closed forms, and the modal response against the
// equations it solves (the damped, forced solution: modal_damped_test.cc).
#include "core/modal.h"
#include "tests/support.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <ostream>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/LU>
#include <boost/numeric/odeint.hpp>

#include "core/error.h"

namespace modalbench {

// Names a parameterised case by its state (found by GoogleTest through ADL).
void PrintTo(const PlanarState& s, std::ostream* os) {
  *os << "(theta " << s.theta << ", x " << s.x << ", thetadot " << s.thetadot << ", xdot " << s.xdot
      << ")";
}

namespace {

using testing::kDeg;
using testing::paper_with_bob;

// docs/model.md prints six decimals: agree to half a unit in the last place.
constexpr double kPrinted = 5e-7;

TEST(ModalTest, PointMassMatchesModelReferenceNumbers) {
  const ModalSolution m = solve_modes(Parameters{});
  EXPECT_NEAR(m.characteristic_polynomial[0], 3.84, 1e-12);
  EXPECT_NEAR(m.characteristic_polynomial[1], -182.176, 1e-10);
  EXPECT_NEAR(m.characteristic_polynomial[2], 1569.6, 1e-9);
  EXPECT_NEAR(m.eigenvalues(0), 11.314064, kPrinted);
  EXPECT_NEAR(m.eigenvalues(1), 36.127603, kPrinted);
  EXPECT_NEAR(m.omega(0), 3.363638, kPrinted);
  EXPECT_NEAR(m.omega(1), 6.010624, kPrinted);
  EXPECT_NEAR(m.frequency_hz(0), 0.535340, kPrinted);
  EXPECT_NEAR(m.frequency_hz(1), 0.956621, kPrinted);
  EXPECT_NEAR(m.ratio(0), 0.622750, kPrinted);
  EXPECT_NEAR(m.ratio(1), -0.171283, kPrinted);
  EXPECT_EQ(m.shapes(0, 0), 1.0);
  EXPECT_EQ(m.shapes(0, 1), 1.0);
}

TEST(ModalTest, PointMassModalAmplitudesFromThePaperInitialState) {
  const ModalResponse r = linear_response(Parameters{}, {5 * kDeg, 0.02, 0, 0});
  EXPECT_NEAR(r.amplitude(0), 0.044012, kPrinted);
  EXPECT_NEAR(r.amplitude(1), 0.043254, kPrinted);
  EXPECT_EQ(r.phase(0), 0.0);
  EXPECT_EQ(r.phase(1), 0.0);
  EXPECT_FALSE(std::signbit(r.phase(0)));  // not -0: it is printed
}

TEST(ModalTest, FiniteBobMatchesModelReferenceNumbers) {
  const ModalSolution m = solve_modes(paper_with_bob());
  EXPECT_NEAR(m.omega(0), 3.363548, kPrinted);
  EXPECT_NEAR(m.omega(1), 6.010035, kPrinted);
  EXPECT_NEAR(m.ratio(0), 0.622679, kPrinted);
  EXPECT_NEAR(m.ratio(1), -0.171346, kPrinted);
}

TEST(ModalTest, EigenvaluesAreRootsOfTheCharacteristicPolynomial) {
  for (const Parameters& p : {Parameters{}, paper_with_bob()}) {
    const ModalSolution m = solve_modes(p);
    const auto& c = m.characteristic_polynomial;
    for (int i = 0; i < 2; ++i) {
      const double l = m.eigenvalues(i);
      EXPECT_NEAR((c[0] * l + c[1]) * l + c[2], 0.0, 1e-10 * c[2]);
      EXPECT_NEAR(m.omega(i) * m.omega(i), l, 1e-12 * l);
      EXPECT_NEAR(m.frequency_hz(i) * 2 * std::numbers::pi, m.omega(i), 1e-14 * m.omega(i));
    }
    // K phi = lambda M phi for each mode.
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector2d residual =
          m.stiffness * m.shapes.col(i) - m.eigenvalues(i) * m.mass * m.shapes.col(i);
      EXPECT_LT(residual.norm(), 1e-13 * m.stiffness.norm());
    }
  }
}

// k = 0: the bare pendulum (sqrt(g/L) for a point mass) and a free cart.
TEST(ModalTest, NoSpringGivesTheBarePendulumAndAFreeCart) {
  Parameters p;
  p.k = 0.0;
  const ModalSolution m = solve_modes(p);
  EXPECT_EQ(m.omega(0), 0.0);
  EXPECT_NEAR(m.omega(1), std::sqrt(p.g / p.L), 1e-14);
  EXPECT_EQ(m.shapes(0, 0), 0.0);  // the free cart: the pendulum does not move
  EXPECT_EQ(m.shapes(1, 0), 1.0);
  EXPECT_EQ(m.ratio(1), 0.0);  // the pendulum mode does not move the cart
  EXPECT_TRUE(std::isinf(m.ratio(0)));

  // The cart drifts at its initial speed.
  const ModalResponse r = linear_response(p, {0.01, 0.02, 0.0, 0.5});
  const PlanarState s = r.state(2.0);
  EXPECT_NEAR(s.x, 0.02 + 0.5 * 2.0, 1e-14);
  EXPECT_NEAR(s.xdot, 0.5, 1e-14);
  EXPECT_NEAR(s.theta, 0.01 * std::cos(std::sqrt(p.g / p.L) * 2.0), 1e-14);
  EXPECT_TRUE(std::isnan(r.amplitude(0)));
}

// a = 0 (core only; scenarios require a > 0): the cart decouples, sqrt(k/m2).
TEST(ModalTest, AttachmentAtThePivotDecouplesTheCart) {
  Parameters p;
  p.a = 0.0;
  const ModalSolution m = solve_modes(p);
  EXPECT_NEAR(m.omega(0), std::sqrt(p.k / p.m2), 1e-13);
  EXPECT_NEAR(m.omega(1), std::sqrt(p.g / p.L), 1e-13);
}

class ModalResponseTest : public ::testing::TestWithParam<PlanarState> {};

TEST_P(ModalResponseTest, MatchesItsInitialConditions) {
  const PlanarState s0 = GetParam();
  const PlanarState s = linear_response(paper_with_bob(), s0).state(0.0);
  EXPECT_NEAR(s.theta, s0.theta, 1e-16);
  EXPECT_NEAR(s.x, s0.x, 1e-16);
  EXPECT_NEAR(s.thetadot, s0.thetadot, 1e-15);
  EXPECT_NEAR(s.xdot, s0.xdot, 1e-15);
}

TEST_P(ModalResponseTest, SatisfiesTheLinearEquations) {
  const Parameters p = paper_with_bob();
  const ModalResponse r = linear_response(p, GetParam());
  const Eigen::Matrix2d m = mass_matrix(p);
  const Eigen::Matrix2d k = stiffness_matrix(p);
  for (double t : {0.0, 0.37, 2.5, 9.99}) {
    // q'' from the modal coordinates, eta_i'' = -omega_i^2 eta_i.
    const Eigen::Vector4d eta = r.modal_state(t);
    const Eigen::Vector2d etaddot = -r.modes.eigenvalues.cwiseProduct(eta.head<2>());
    const Eigen::Vector2d qddot = r.modes.shapes * etaddot;
    const PlanarState s = r.state(t);
    const Eigen::Vector2d q(s.theta, s.x);
    const Eigen::Vector2d residual = m * qddot + k * q;
    EXPECT_LT(residual.norm(), 1e-15 * (k * q).norm() + 1e-17) << "t = " << t;
    // q' is the derivative of q.
    const double h = 1e-5;
    const PlanarState a = r.state(t + h);
    const PlanarState b = r.state(t - h);
    EXPECT_NEAR((a.theta - b.theta) / (2 * h), s.thetadot, 1e-8);
    EXPECT_NEAR((a.x - b.x) / (2 * h), s.xdot, 1e-8);
  }
}

// The paper's form: q = sum_i phi_i R_i cos(omega_i t + psi_i).
TEST_P(ModalResponseTest, AmplitudeAndPhaseReconstructTheResponse) {
  const ModalResponse r = linear_response(paper_with_bob(), GetParam());
  for (double t : {0.0, 1.3, 7.7}) {
    Eigen::Vector2d q = Eigen::Vector2d::Zero();
    for (int i = 0; i < 2; ++i) {
      q += r.modes.shapes.col(i) * r.amplitude(i) * std::cos(r.modes.omega(i) * t + r.phase(i));
    }
    const PlanarState s = r.state(t);
    EXPECT_NEAR(q(0), s.theta, 1e-15);
    EXPECT_NEAR(q(1), s.x, 1e-15);
  }
}

// The eq. 16 coefficients reproduce the response.
TEST_P(ModalResponseTest, TermsReproduceTheResponse) {
  const ModalResponse r = linear_response(paper_with_bob(), GetParam());
  const ModalResponse::Terms terms = r.terms();
  const double t = 4.2;
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  for (int i = 0; i < 2; ++i) {
    const double w = r.modes.omega(i);
    sum += terms.cos.col(i) * std::cos(w * t) + terms.sin.col(i) * std::sin(w * t);
  }
  const PlanarState s = r.state(t);
  EXPECT_NEAR(sum(0), s.theta, 1e-16);
  EXPECT_NEAR(sum(1), s.x, 1e-16);
  EXPECT_NEAR(sum(2), s.thetadot, 1e-15);
  EXPECT_NEAR(sum(3), s.xdot, 1e-15);
}

INSTANTIATE_TEST_SUITE_P(InitialStates, ModalResponseTest,
                         ::testing::Values(PlanarState{5 * kDeg, 0.02, 0.0, 0.0},
                                           PlanarState{0.0, 0.0, 0.3, 0.0},
                                           PlanarState{-2 * kDeg, 0.01, 0.1, -0.05},
                                           PlanarState{0.0, 0.0, 0.0, 0.2}));

TEST(ModalTest, StartingOnAModeShapeExcitesThatModeOnly) {
  const Parameters p = paper_with_bob();
  const ModalSolution m = solve_modes(p);
  for (int i = 0; i < 2; ++i) {
    const double theta0 = 5 * kDeg;
    const ModalResponse r = linear_response(p, {theta0, m.ratio(i) * theta0, 0.0, 0.0});
    EXPECT_NEAR(r.amplitude(i), theta0, 1e-15);
    EXPECT_NEAR(r.amplitude(1 - i), 0.0, 1e-16) << "mode " << i + 1;
  }
}

}  // namespace
}  // namespace modalbench
