// Tests core/modal's damped, forced solution (docs/model.md, section 8):
// against its reference numbers, an independent integration of the linear
// equations and a direct solve of the receptance.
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
namespace {

using testing::kDeg;
using testing::paper_with_bob;

// The paper's parameters with the damping of the built-in `damped` scenario.
Parameters damped(double bob_radius) {
  Parameters p;
  p.bob_radius = bob_radius;
  p.c_theta = 0.1;
  p.c_x = 1.0;
  return p;
}

// |computed - expected| within `rel` of |expected|.
void expect_relative(double computed, double expected, double rel, const char* what) {
  EXPECT_LE(std::abs(computed - expected), rel * std::abs(expected))
      << what << ": computed " << computed << ", expected " << expected;
}

// Reference values computed independently in double precision with NumPy
// (numpy.linalg.eigvals of A, numpy.linalg.inv of K - Omega^2 M + i Omega C),
// printed to 17 digits.
struct DampedReference {
  double bob_radius;
  std::array<double, 4> lambda;  // Re, Im of lambda_1; Re, Im of lambda_2
  std::array<double, 2> omega;
  std::array<double, 2> zeta;
  std::array<double, 4> at_4_5;     // F0 = 1 N at 4.5 rad/s: theta amp, phase, x amp, phase
  std::array<double, 4> at_omega1;  // F0 = 0.2 N at omega_1 = |lambda_1|
};

const DampedReference kPointMass{
    0.0,
    {-0.082209889941103065, 3.362634912061055, -0.079248443392230333, 6.0100994980532638},
    {3.3636396979783654, 6.0106219555284115},
    {0.024440753862702162, 0.013184732624772667},
    {0.036547152157295898, -3.1038725305257762, 0.01233651760192263, -3.0371664221257411},
    {0.075888665734284336, -1.5922783554253368, 0.047276874579612785, -1.5652785645691758}};
const DampedReference kFiniteBob{
    0.01,
    {-0.082205255569119021, 3.3625443062347493, -0.079233551395806762, 6.0095105016157815},
    {3.3635490059511421, 6.0100328139451245},
    {0.024440035041461534, 0.013183547219902119},
    {0.036551838383712135, -3.103894356849739, 0.012332191218883631, -3.0371562427396923},
    {0.075895814568556916, -1.5922793423394495, 0.047275941751456059, -1.5652772027544775}};

void expect_steady_state(const SteadyState& s, const std::array<double, 4>& ref, double rel) {
  expect_relative(s.theta.amplitude, ref[0], rel, "theta amplitude");
  expect_relative(s.theta.phase, ref[1], rel, "theta phase");
  expect_relative(s.x.amplitude, ref[2], rel, "x amplitude");
  expect_relative(s.x.phase, ref[3], rel, "x phase");
}

void PrintTo(const DampedReference& r, std::ostream* os) { *os << "bob_radius " << r.bob_radius; }

class DampedReferenceTest : public ::testing::TestWithParam<DampedReference> {};

TEST_P(DampedReferenceTest, EigenvaluesFrequenciesAndDampingRatios) {
  const DampedReference& ref = GetParam();
  const DampedModes d = solve_damped_modes(damped(ref.bob_radius));
  constexpr double kRel = 1e-8;
  for (int j = 0; j < 2; ++j) {
    const std::size_t u = static_cast<std::size_t>(j);
    // The member with Im > 0 first, then its conjugate.
    expect_relative(d.eigenvalues(2 * j).real(), ref.lambda[2 * u], kRel, "Re lambda");
    expect_relative(d.eigenvalues(2 * j).imag(), ref.lambda[2 * u + 1], kRel, "Im lambda");
    EXPECT_EQ(d.eigenvalues(2 * j + 1), std::conj(d.eigenvalues(2 * j)));
    expect_relative(d.omega(j), ref.omega[u], kRel, "omega");
    expect_relative(d.damping_ratio(j), ref.zeta[u], kRel, "zeta");
    expect_relative(d.damped_omega(j), ref.lambda[2 * u + 1], kRel, "omega_d");
    EXPECT_FALSE(d.overdamped.at(u));
    EXPECT_EQ(d.shapes(0, j), std::complex<double>(1.0, 0.0));
  }
  EXPECT_TRUE(d.diagonalisable);
}

TEST_P(DampedReferenceTest, SteadyStatesBetweenTheModesAndAtTheFirst) {
  const DampedReference& ref = GetParam();
  Parameters p = damped(ref.bob_radius);
  p.F0 = 1.0;
  expect_steady_state(steady_state(p, 4.5), ref.at_4_5, 1e-8);
  p.F0 = 0.2;
  expect_steady_state(steady_state(p, solve_damped_modes(p).omega(0)), ref.at_omega1, 1e-8);
}

// The same numbers as docs/model.md's section 8 prints them (8 decimals, or
// 9 significant digits): each within half a unit of its last digit of ours.
TEST(DampedModalTest, PrintedReferenceNumbersRoundToTheComputedOnes) {
  struct Printed {
    double bob_radius;
    std::array<double, 4> lambda;
    std::array<double, 2> omega, zeta;
    std::array<double, 4> at_4_5, at_omega1;
  };
  const Printed printed[] = {{0.0,
                              {-0.08220989, 3.36263491, -0.07924844, 6.01009950},
                              {3.36363970, 6.01062196},
                              {0.02444075, 0.01318473},
                              {3.65471522e-2, -3.10387253, 1.23365176e-2, -3.03716642},
                              {7.58886657e-2, -1.59227836, 4.72768746e-2, -1.56527856}},
                             {0.01,
                              {-0.08220526, 3.36254431, -0.07923355, 6.00951050},
                              {3.36354901, 6.01003281},
                              {0.02444004, 0.01318355},
                              {3.65518384e-2, -3.10389436, 1.23321912e-2, -3.03715624},
                              {7.58958146e-2, -1.59227934, 4.72759418e-2, -1.56527720}}};
  constexpr double kDecimal = 5e-9 + 1e-15;  // half a unit of the 8th decimal
  for (const Printed& v : printed) {
    Parameters p = damped(v.bob_radius);
    const DampedModes d = solve_damped_modes(p);
    for (int j = 0; j < 2; ++j) {
      const std::size_t u = static_cast<std::size_t>(j);
      EXPECT_NEAR(d.eigenvalues(2 * j).real(), v.lambda[2 * u], kDecimal);
      EXPECT_NEAR(d.eigenvalues(2 * j).imag(), v.lambda[2 * u + 1], kDecimal);
      EXPECT_NEAR(d.omega(j), v.omega[u], kDecimal);
      EXPECT_NEAR(d.damping_ratio(j), v.zeta[u], kDecimal);
    }
    p.F0 = 1.0;
    const SteadyState a = steady_state(p, 4.5);
    p.F0 = 0.2;
    const SteadyState b = steady_state(p, d.omega(0));
    for (const auto& [s, ref] : {std::pair{a, v.at_4_5}, std::pair{b, v.at_omega1}}) {
      EXPECT_NEAR(s.theta.amplitude, ref[0], 5e-11 + 1e-17);  // 9 significant digits
      EXPECT_NEAR(s.theta.phase, ref[1], kDecimal);
      EXPECT_NEAR(s.x.amplitude, ref[2], 5e-11 + 1e-17);
      EXPECT_NEAR(s.x.phase, ref[3], kDecimal);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Bobs, DampedReferenceTest, ::testing::Values(kPointMass, kFiniteBob),
                         [](const auto& param_info) {
                           return param_info.param.bob_radius == 0.0 ? std::string("PointMass")
                                                                     : std::string("FiniteBob");
                         });

// A v = lambda v, and lambda solves det(lambda^2 M + lambda C + K) = 0, for
// light damping, an overdamped cart and undamped forcing.
TEST(DampedModalTest, EigenpairsSolveTheStateSpaceAndTheQuadraticProblem) {
  Parameters over = damped(0.01);
  over.c_x = 300.0;
  Parameters undamped_forced = paper_with_bob();
  undamped_forced.F0 = 1.0;
  undamped_forced.Omega = 4.5;
  for (const Parameters& p : {damped(0.0), damped(0.01), over, undamped_forced}) {
    const DampedModes d = solve_damped_modes(p);
    const Eigen::Matrix4cd a = d.state_matrix.cast<std::complex<double>>();
    for (int k = 0; k < 4; ++k) {
      const std::complex<double> l = d.eigenvalues(k);
      const Eigen::Vector4cd v = d.eigenvectors.col(k);
      EXPECT_LT((a * v - l * v).norm(), 1e-13 * a.norm() * v.norm()) << k;
      const Eigen::Matrix2cd q =
          (l * l * mass_matrix(p) + l * damping_matrix(p) + stiffness_matrix(p))
              .cast<std::complex<double>>();
      // det = q00 q11 - q01 q10 against the size of its products, each entry
      // measured by the size of its terms (they cancel in a strongly damped
      // mode).
      const Eigen::Matrix2d size = std::norm(l) * mass_matrix(p) + std::abs(l) * damping_matrix(p) +
                                   stiffness_matrix(p).cwiseAbs();
      const double scale = size(0, 0) * size(1, 1) + size(0, 1) * size(1, 0);
      EXPECT_LT(std::abs(q.determinant()), 1e-13 * scale) << k;
    }
    EXPECT_LE(d.omega(0), d.omega(1));
  }
}

// c_x = 300 N s/m: the cart's mode is overdamped, two real eigenvalues whose
// product is omega^2 and whose sum is -2 zeta omega.
TEST(DampedModalTest, AnOverdampedModeHasRealEigenvaluesAndZetaAboveOne) {
  Parameters p = damped(0.01);
  p.c_x = 300.0;
  const DampedModes d = solve_damped_modes(p);
  int over = -1;
  for (int j = 0; j < 2; ++j) {
    if (d.overdamped.at(static_cast<std::size_t>(j))) over = j;
  }
  ASSERT_GE(over, 0);
  EXPECT_FALSE(d.overdamped.at(static_cast<std::size_t>(1 - over)));
  const std::complex<double> la = d.eigenvalues(2 * over);
  const std::complex<double> lb = d.eigenvalues(2 * over + 1);
  EXPECT_EQ(la.imag(), 0.0);
  EXPECT_EQ(lb.imag(), 0.0);
  EXPECT_LT(la.real(), 0.0);
  EXPECT_LE(std::abs(la), std::abs(lb));
  EXPECT_NEAR(d.omega(over) * d.omega(over), la.real() * lb.real(), 1e-12 * la.real() * lb.real());
  EXPECT_GT(d.damping_ratio(over), 1.0);
  EXPECT_NEAR(-2.0 * d.damping_ratio(over) * d.omega(over), la.real() + lb.real(),
              1e-12 * std::abs(la.real() + lb.real()));
  EXPECT_EQ(d.damped_omega(over), 0.0);
  EXPECT_EQ(d.shapes(0, over).imag(), 0.0);
}

// H(Omega) against a direct solve of the real 4x4 form of
// (K - Omega^2 M + i Omega C)(u + i v) = f: [[D, -Omega C], [Omega C, D]] (u, v) = (f, 0).
TEST(DampedModalTest, ReceptanceAgreesWithADirectRealSolve) {
  Parameters p = damped(0.01);
  p.F0 = 0.7;
  p.T0 = -0.3;
  for (double omega : {0.5, 3.36, 4.5, 6.01, 40.0}) {
    const Eigen::Matrix2d dyn = stiffness_matrix(p) - omega * omega * mass_matrix(p);
    const Eigen::Matrix2d wc = omega * damping_matrix(p);
    Eigen::Matrix4d big;
    big << dyn, -wc, wc, dyn;
    Eigen::Vector4d rhs;
    rhs << forcing_amplitudes(p), 0.0, 0.0;
    const Eigen::Vector4d uv = big.fullPivLu().solve(rhs);
    const Eigen::Vector2cd direct(std::complex<double>(uv(0), uv(2)),
                                  std::complex<double>(uv(1), uv(3)));
    const Eigen::Vector2cd h =
        receptance(p, omega) * forcing_amplitudes(p).cast<std::complex<double>>();
    EXPECT_LT((h - direct).norm(), 1e-13 * direct.norm()) << "Omega = " << omega;
    // And steady_state is |H f| and arg(H f).
    const SteadyState s = steady_state(p, omega);
    EXPECT_NEAR(s.theta.amplitude, std::abs(direct(0)), 1e-13 * std::abs(direct(0)));
    EXPECT_NEAR(s.x.amplitude, std::abs(direct(1)), 1e-13 * std::abs(direct(1)));
    EXPECT_NEAR(s.theta.phase, std::arg(direct(0)), 1e-12);
    EXPECT_NEAR(s.x.phase, std::arg(direct(1)), 1e-12);
  }
}

// The linear equations M q'' + C q' + K q = f sin(Omega t) integrated by
// Boost.Odeint (Bulirsch-Stoer at 1e-14), against state(t).
std::vector<PlanarState> integrate_linear(const Parameters& p, const PlanarState& s0,
                                          const std::vector<double>& times) {
  namespace odeint = boost::numeric::odeint;
  using Vec = std::array<double, 4>;
  const Eigen::Matrix2d m = mass_matrix(p);
  const Eigen::Matrix2d k = stiffness_matrix(p);
  const Eigen::Matrix2d c = damping_matrix(p);
  const Eigen::Vector2d f = forcing_amplitudes(p);
  auto system = [&](const Vec& y, Vec& dy, double t) {
    const Eigen::Vector2d q(y[0], y[1]);
    const Eigen::Vector2d v(y[2], y[3]);
    const Eigen::Vector2d acc = m.inverse() * (f * std::sin(p.Omega * t) - c * v - k * q);
    dy = {y[2], y[3], acc(0), acc(1)};
  };
  Vec y{s0.theta, s0.x, s0.thetadot, s0.xdot};
  std::vector<PlanarState> out;
  double t = 0.0;
  for (double target : times) {
    if (target > t) {
      odeint::bulirsch_stoer<Vec> stepper(1e-14, 1e-14);
      odeint::integrate_adaptive(stepper, system, y, t, target, 1e-4);
      t = target;
    }
    out.push_back({y[0], y[1], y[2], y[3]});
  }
  return out;
}

struct LinearCase {
  const char* name;
  Parameters p;
  PlanarState s0;
};

std::vector<LinearCase> linear_cases() {
  const PlanarState paper_start{5 * kDeg, 0.02, 0.0, 0.0};
  const PlanarState moving{-2 * kDeg, 0.01, 0.1, -0.05};
  std::vector<LinearCase> cases;
  cases.push_back({"FreeDamped", damped(0.01), paper_start});
  Parameters forced = damped(0.01);
  forced.F0 = 1.0;
  forced.Omega = 4.5;
  cases.push_back({"ForcedDampedFromRest", forced, PlanarState{}});
  Parameters resonance = damped(0.01);
  resonance.F0 = 0.2;
  resonance.Omega = 3.36354901;
  cases.push_back({"ResonanceFromRest", resonance, PlanarState{}});
  Parameters both = damped(0.0);
  both.F0 = -0.5;
  both.T0 = 0.2;
  both.Omega = 7.3;
  cases.push_back({"TorqueAndForceMoving", both, moving});
  Parameters undamped_forced = paper_with_bob();
  undamped_forced.F0 = 1.0;
  undamped_forced.Omega = 4.5;
  cases.push_back({"UndampedForcedOffResonance", undamped_forced, moving});
  Parameters over = damped(0.01);
  over.c_x = 300.0;
  over.F0 = 2.0;
  over.Omega = 2.0;
  cases.push_back({"OverdampedCartForced", over, paper_start});
  // k = 0 and no cart damping: the free cart is a double eigenvalue 0 of A
  // with one eigenvector; the response takes the matrix exponential.
  Parameters free_cart = damped(0.01);
  free_cart.k = 0.0;
  free_cart.c_x = 0.0;
  cases.push_back({"FreeCartNotDiagonalisable", free_cart, moving});
  return cases;
}

void PrintTo(const LinearCase& c, std::ostream* os) { *os << c.name; }

class LinearResponseTest : public ::testing::TestWithParam<LinearCase> {};

TEST_P(LinearResponseTest, AgreesWithAnIndependentIntegration) {
  const LinearCase& c = GetParam();
  const ModalResponse r = linear_response(c.p, c.s0);
  ASSERT_TRUE(r.damped.has_value());
  EXPECT_EQ(r.damped->modes.diagonalisable, c.p.k != 0.0);
  std::vector<double> times;
  for (double t = 0.0; t <= 20.0; t += 0.37) times.push_back(t);
  const std::vector<PlanarState> ode = integrate_linear(c.p, c.s0, times);
  double peak_q = 0.0;
  double peak_v = 0.0;
  for (const PlanarState& s : ode) {
    peak_q = std::max({peak_q, std::abs(s.theta), std::abs(s.x)});
    peak_v = std::max({peak_v, std::abs(s.thetadot), std::abs(s.xdot)});
  }
  for (std::size_t i = 0; i < times.size(); ++i) {
    const PlanarState s = r.state(times[i]);
    const PlanarState& e = ode[i];
    EXPECT_NEAR(s.theta, e.theta, 1e-11 * peak_q) << "t = " << times[i];
    EXPECT_NEAR(s.x, e.x, 1e-11 * peak_q) << "t = " << times[i];
    EXPECT_NEAR(s.thetadot, e.thetadot, 1e-11 * peak_v) << "t = " << times[i];
    EXPECT_NEAR(s.xdot, e.xdot, 1e-11 * peak_v) << "t = " << times[i];
  }
}

TEST_P(LinearResponseTest, StartsAtItsInitialState) {
  const LinearCase& c = GetParam();
  const PlanarState s = linear_response(c.p, c.s0).state(0.0);
  EXPECT_NEAR(s.theta, c.s0.theta, 1e-16);
  EXPECT_NEAR(s.x, c.s0.x, 1e-16);
  EXPECT_NEAR(s.thetadot, c.s0.thetadot, 1e-15);
  EXPECT_NEAR(s.xdot, c.s0.xdot, 1e-15);
}

INSTANTIATE_TEST_SUITE_P(Cases, LinearResponseTest, ::testing::ValuesIn(linear_cases()),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

// Damped and forced, the transient dies away and the steady state of the
// receptance is left: after 40 time constants of the slower decay, state(t)
// is the steady state to round-off, and that is |H f| sin(Omega t + arg).
TEST(DampedModalTest, ForcedResponseSettlesOnTheSteadyState) {
  Parameters p = damped(0.01);
  p.F0 = 1.0;
  p.Omega = 4.5;
  const ModalResponse r = linear_response(p, PlanarState{});
  const DampedModes& d = r.damped->modes;
  const double slowest = std::min(-d.eigenvalues(0).real(), -d.eigenvalues(2).real());
  const double t = 40.0 / slowest;
  const SteadyState ss = steady_state(p, p.Omega);
  const PlanarState s = r.state(t);
  EXPECT_NEAR(s.theta, ss.theta.amplitude * std::sin(p.Omega * t + ss.theta.phase),
              1e-18 + 1e-12 * ss.theta.amplitude);
  EXPECT_NEAR(s.x, ss.x.amplitude * std::sin(p.Omega * t + ss.x.phase), 1e-12 * ss.x.amplitude);
  EXPECT_NEAR(s.xdot, ss.x.amplitude * p.Omega * std::cos(p.Omega * t + ss.x.phase),
              1e-12 * ss.x.amplitude * p.Omega);
  // Started on the steady state, there is no transient.
  const PlanarState z0 = r.damped->steady_state_at(0.0);
  const ModalResponse on = linear_response(p, z0);
  for (double u : {0.3, 5.0, 17.0}) {
    const PlanarState a = on.state(u);
    const PlanarState b = on.damped->steady_state_at(u);
    EXPECT_NEAR(a.theta, b.theta, 1e-15);
    EXPECT_NEAR(a.x, b.x, 1e-15);
  }
}

// Undamped and forced exactly at a natural frequency there is no steady
// state: an input error, not a wrong number.
TEST(DampedModalTest, UndampedForcingAtANaturalFrequencyIsRefused) {
  Parameters p = paper_with_bob();
  p.F0 = 1.0;
  p.Omega = solve_modes(p).omega(0);
  EXPECT_THROW(linear_response(p, PlanarState{}), InputError);
}

// Undamped and unforced: the modal sum of section 3, bit for bit. The values
// are those of the code before the damped solution existed (the same build
// settings, printed as hexadecimal floats), and the formula written out here.
TEST(DampedModalTest, UndampedUnforcedResponseIsUnchangedBitForBit) {
  const Parameters p = paper_with_bob();
  const PlanarState starts[2] = {{5 * kDeg, 0.02, 0, 0}, {-2 * kDeg, 0.01, 0.1, -0.05}};
  const double times[3] = {0.5, 3.7, 9.99};
  const PlanarState before[2][3] = {
      {{-0x1.86ea79159cca9p-5, 0x1.1a29d190f80dp-8, -0x1.75d715c695a42p-3, -0x1.5e790c168d704p-4},
       {0x1.cb29d200a198p-10, 0x1.19c5ac0d1d175p-5, 0x1.4c97510a1f724p-4, 0x1.40f0b4a28becp-12},
       {-0x1.0e721f79d29b4p-4, -0x1.2233c98381564p-7, -0x1.0484cbd03f1e6p-5,
        -0x1.72f65715b7691p-4}},
      {{0x1.eba7fd9a61fc9p-6, -0x1.f547989ec2a04p-7, -0x1.ea500c852db4ap-4, 0x1.5f25db2a99403p-7},
       {0x1.43fbf1d390644p-5, -0x1.a4d44001d6b0cp-10, -0x1.e0933f69c0618p-3, 0x1.2e0e6cba24c54p-7},
       {0x1.0e750bc79d08dp-6, -0x1.ae2af1e5b38edp-7, -0x1.a44196b6900d8p-3, 0x1.60f5880598decp-5}}};
  for (int i = 0; i < 2; ++i) {
    const ModalResponse r = linear_response(p, starts[i]);
    EXPECT_FALSE(r.damped.has_value());
    for (int j = 0; j < 3; ++j) {
      const double t = times[j];
      EXPECT_EQ(r.state(t), State(before[i][j])) << "start " << i << ", t = " << t;
      // eta_i = A_i cos(w t) + B_i sin(w t), q = Phi eta.
      Eigen::Vector2d eta;
      Eigen::Vector2d etadot;
      for (int m = 0; m < 2; ++m) {
        const double w = r.modes.omega(m);
        const double c = std::cos(w * t);
        const double s = std::sin(w * t);
        eta(m) = r.cos_coefficient(m) * c + r.sin_coefficient(m) * s;
        etadot(m) = w * (r.sin_coefficient(m) * c - r.cos_coefficient(m) * s);
      }
      const Eigen::Vector2d q = r.modes.shapes * eta;
      const Eigen::Vector2d qdot = r.modes.shapes * etadot;
      EXPECT_EQ(r.state(t), State(PlanarState{q(0), q(1), qdot(0), qdot(1)}));
    }
  }
}

// Undamped, unforced: solve_damped_modes gives +-i omega of the symmetric
// solver exactly, zeta 0 and omega_d = omega.
TEST(DampedModalTest, UndampedStateSpaceModesAreTheSymmetricSolversExactly) {
  const ModalSolution m = solve_modes(paper_with_bob());
  const DampedModes d = solve_damped_modes(paper_with_bob());
  for (int j = 0; j < 2; ++j) {
    EXPECT_EQ(d.eigenvalues(2 * j), std::complex<double>(0.0, m.omega(j)));
    EXPECT_EQ(d.eigenvalues(2 * j + 1), std::complex<double>(0.0, -m.omega(j)));
    EXPECT_EQ(d.omega(j), m.omega(j));
    EXPECT_EQ(d.damped_omega(j), m.omega(j));
    EXPECT_EQ(d.damping_ratio(j), 0.0);
    EXPECT_EQ(d.shapes(1, j).real(), m.shapes(1, j));
  }
}

}  // namespace
}  // namespace modalbench
