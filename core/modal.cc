#include "core/modal.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <unsupported/Eigen/MatrixFunctions>

#include "core/error.h"

namespace modalbench {

double ModalSolution::ratio(int i) const {
  const double theta = shapes(0, i);
  return theta == 0.0 ? std::numeric_limits<double>::infinity()
                      : shapes(shapes.rows() - 1, i) / theta;
}

namespace {

bool is_ball(const Parameters& p) { return p.joint == Joint::kBall; }

// The planar (theta, x) part of a spherical system: the same parameters on
// a hinge.
Parameters planar_part(const Parameters& p) {
  Parameters h = p;
  h.joint = Joint::kHinge;
  h.T0 = 0.0;  // the ball joint takes no torque about a fixed axis
  return h;
}

// The spherical system's phi mode: I phi'' + c_theta phi' + m1 g L phi = 0.
double phi_stiffness(const Parameters& p) { return p.m1 * p.g * p.L; }

// Where the planar state (theta, x, thetadot, xdot) and phi's (phi, phidot)
// sit in the spherical state (theta, phi, x, thetadot, phidot, xdot).
constexpr int kPlanarInBall[4] = {0, 2, 3, 5};
constexpr int kPhiInBall[2] = {1, 4};
// Where the planar coordinates (theta, x) sit among (theta, phi, x).
constexpr int kPlanarCoordinateInBall[2] = {0, 2};

ModalSolution solve_planar_modes(const Parameters& p);

}  // namespace

Eigen::MatrixXd linear_mass_matrix(const Parameters& p) {
  if (!is_ball(p)) return mass_matrix(p);
  const Eigen::Matrix2d m = mass_matrix(p);
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(3, 3);
  out(0, 0) = m(0, 0);
  out(1, 1) = pivot_inertia(p);
  out(2, 2) = m(1, 1);
  return out;
}

Eigen::MatrixXd linear_stiffness_matrix(const Parameters& p) {
  if (!is_ball(p)) return stiffness_matrix(p);
  const Eigen::Matrix2d k = stiffness_matrix(p);
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(3, 3);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c)
      out(kPlanarCoordinateInBall[r], kPlanarCoordinateInBall[c]) = k(r, c);
  }
  out(1, 1) = phi_stiffness(p);
  return out;
}

Eigen::MatrixXd linear_damping_matrix(const Parameters& p) {
  if (!is_ball(p)) return damping_matrix(p);
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(3, 3);
  out(0, 0) = p.c_theta;
  out(1, 1) = p.c_theta;
  out(2, 2) = p.c_x;
  return out;
}

Eigen::VectorXd linear_forcing_amplitudes(const Parameters& p) {
  if (!is_ball(p)) return forcing_amplitudes(p);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3);
  f(2) = p.F0;
  return f;
}

ModalSolution solve_modes(const Parameters& p) {
  if (!is_ball(p)) return solve_planar_modes(p);
  // Block-diagonal: the planar pair's modes (theta, 0, x) and phi's (0, 1, 0).
  const ModalSolution planar = solve_planar_modes(planar_part(p));
  ModalSolution s;
  s.mass = linear_mass_matrix(p);
  s.stiffness = linear_stiffness_matrix(p);
  const double inertia = pivot_inertia(p);
  const double kphi = phi_stiffness(p);
  // det(K - lambda M) = (c2 lambda^2 + c1 lambda + c0) (kphi - inertia lambda).
  const std::vector<double>& c = planar.characteristic_polynomial;
  s.characteristic_polynomial = {-inertia * c[0], c[0] * kphi - inertia * c[1],
                                 c[1] * kphi - inertia * c[2], c[2] * kphi};
  struct Mode {
    double lambda;
    Eigen::Vector3d shape;
  };
  std::vector<Mode> modes;
  for (int i = 0; i < 2; ++i) {
    modes.push_back(
        {planar.eigenvalues(i), Eigen::Vector3d(planar.shapes(0, i), 0.0, planar.shapes(1, i))});
  }
  modes.push_back({kphi / inertia, Eigen::Vector3d(0.0, 1.0, 0.0)});
  std::stable_sort(modes.begin(), modes.end(),
                   [](const Mode& a, const Mode& b) { return a.lambda < b.lambda; });
  s.eigenvalues.resize(3);
  s.omega.resize(3);
  s.frequency_hz.resize(3);
  s.shapes.resize(3, 3);
  for (int i = 0; i < 3; ++i) {
    const Mode& m = modes[static_cast<std::size_t>(i)];
    s.eigenvalues(i) = m.lambda;
    s.omega(i) = std::sqrt(m.lambda);
    s.frequency_hz(i) = s.omega(i) / (2.0 * std::numbers::pi);
    s.shapes.col(i) = m.shape;
  }
  return s;
}

namespace {

ModalSolution solve_planar_modes(const Parameters& p) {
  ModalSolution s;
  const Eigen::Matrix2d m = mass_matrix(p);
  const Eigen::Matrix2d k = stiffness_matrix(p);
  s.mass = m;
  s.stiffness = k;
  s.characteristic_polynomial = {
      m(0, 0) * m(1, 1),
      -(k(0, 0) * m(1, 1) + k(1, 1) * m(0, 0)),
      k(0, 0) * k(1, 1) - k(0, 1) * k(1, 0),
  };

  // K and M are symmetric and M is positive definite: the symmetric-definite
  // solver returns real, ascending eigenvalues and M-orthogonal vectors.
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix2d> solver(k, m);
  if (solver.info() != Eigen::Success) {
    throw std::runtime_error("the generalised eigenproblem K phi = lambda M phi did not converge");
  }
  s.eigenvalues = solver.eigenvalues();
  s.omega.resize(2);
  s.frequency_hz.resize(2);
  s.shapes.resize(2, 2);
  const double scale = s.eigenvalues.cwiseAbs().maxCoeff();
  for (int i = 0; i < 2; ++i) {
    // K is positive semi-definite: a slightly negative root is round-off of 0.
    if (s.eigenvalues(i) < 64 * std::numeric_limits<double>::epsilon() * scale) {
      s.eigenvalues(i) = 0.0;
    }
    s.omega(i) = std::sqrt(s.eigenvalues(i));
    s.frequency_hz(i) = s.omega(i) / (2.0 * std::numbers::pi);

    const Eigen::Vector2d v = solver.eigenvectors().col(i);
    // Normalise to theta = 1 (docs/model.md's (1, x/theta)), unless the pendulum
    // takes no part in the mode (the free cart of k = 0).
    if (std::abs(v(0)) > 1e-12 * std::abs(v(1))) {
      s.shapes.col(i) = v / v(0);
    } else {
      s.shapes.col(i) = Eigen::Vector2d(0.0, 1.0);
    }
  }
  return s;
}

Eigen::Matrix4d planar_state_matrix(const Parameters& p) {
  const Eigen::Matrix2d m_inv = mass_matrix(p).inverse();
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
  a.topRightCorner<2, 2>() = Eigen::Matrix2d::Identity();
  a.bottomLeftCorner<2, 2>() = -m_inv * stiffness_matrix(p);
  a.bottomRightCorner<2, 2>() = -m_inv * damping_matrix(p);
  return a;
}

// phi's block of the spherical state matrix, z = (phi, phidot).
Eigen::Matrix2d phi_state_matrix(const Parameters& p) {
  const double inertia = pivot_inertia(p);
  Eigen::Matrix2d a;
  a << 0.0, 1.0, -phi_stiffness(p) / inertia, -p.c_theta / inertia;
  return a;
}

}  // namespace

Eigen::MatrixXd state_matrix(const Parameters& p) {
  if (!is_ball(p)) return planar_state_matrix(p);
  const Eigen::Matrix4d planar = planar_state_matrix(planar_part(p));
  const Eigen::Matrix2d phi = phi_state_matrix(p);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(6, 6);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) a(kPlanarInBall[r], kPlanarInBall[c]) = planar(r, c);
  }
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) a(kPhiInBall[r], kPhiInBall[c]) = phi(r, c);
  }
  return a;
}

namespace {

using Complex = std::complex<double>;

// (1, x/theta) of a mode's q part, or (0, 1) when the pendulum takes no part.
Eigen::Vector2cd normalised_shape(const Eigen::Vector2cd& q) {
  if (std::abs(q(0)) > 1e-12 * std::abs(q(1))) return q / q(0);
  return Eigen::Vector2cd(0.0, 1.0);
}

// Below this reciprocal condition number the eigenvectors are taken as no
// basis (a repeated eigenvalue); cond(V) eps then bounds the loss of digits
// of the modal sum at about 1e-10.
constexpr double kMinEigenvectorRcond = 1e-6;

}  // namespace

namespace {

// The planar system's state-space modes (the arithmetic of 4 x 4 matrices).
DampedModes solve_planar_damped_modes(const Parameters& p) {
  DampedModes d;
  d.damping = damping_matrix(p);
  const Eigen::Matrix4d state = planar_state_matrix(p);
  d.state_matrix = state;
  d.eigenvalues.resize(4);
  d.eigenvectors.resize(4, 4);
  d.omega.resize(2);
  d.damping_ratio.resize(2);
  d.damped_omega.resize(2);
  d.overdamped.assign(2, false);
  d.shapes.resize(2, 2);

  if (!is_damped(p)) {
    // Undamped (and forced): lambda = +-i omega_i of the symmetric solver,
    // eigenvectors (phi_i, +-i omega_i phi_i), so that zeta is 0 and omega_d
    // is omega exactly.
    const ModalSolution u = solve_modes(p);
    for (int j = 0; j < 2; ++j) {
      const double w = u.omega(j);
      const Eigen::Vector2cd phi = u.shapes.col(j).cast<Complex>();
      for (int member = 0; member < 2; ++member) {
        const Complex lambda(0.0, member == 0 ? w : -w);
        Eigen::Vector4cd v;
        v << phi, lambda * phi;
        d.eigenvalues(2 * j + member) = lambda;
        d.eigenvectors.col(2 * j + member) = v.normalized();
      }
      d.omega(j) = w;
      d.damping_ratio(j) = w > 0.0 ? 0.0 : std::numeric_limits<double>::quiet_NaN();
      d.damped_omega(j) = w;
      d.overdamped.at(static_cast<std::size_t>(j)) = false;
      d.shapes.col(j) = phi;
    }
    // omega = 0 (the free cart of k = 0) is a double eigenvalue 0 of A with
    // one eigenvector.
    d.diagonalisable = u.omega.minCoeff() > 0.0;
    return d;
  }

  const Eigen::EigenSolver<Eigen::Matrix4d> solver(state);
  if (solver.info() != Eigen::Success) {
    throw std::runtime_error("the state-space eigenproblem of the damped system did not converge");
  }
  const Eigen::Vector4cd lambda = solver.eigenvalues();
  const Eigen::Matrix4cd vectors = solver.eigenvectors();

  // Group the eigenvalues into modes: each conjugate pair (Eigen returns the
  // members exactly conjugate, Im > 0 and Im < 0) is one; the real ones,
  // ascending in |lambda|, pair up in turn (with one complex pair, the two
  // real ones are the other mode; with four, the pairing is a convention:
  // the response sums all four terms and does not depend on it).
  struct Mode {
    double omega;
    int first;
    int second;
  };
  std::vector<Mode> modes;
  std::vector<int> real;
  for (int k = 0; k < 4; ++k) {
    if (lambda(k).imag() > 0.0) {
      int partner = -1;
      for (int l = 0; l < 4; ++l) {
        if (lambda(l).imag() < 0.0 &&
            (partner < 0 || std::abs(lambda(l) - std::conj(lambda(k))) <
                                std::abs(lambda(partner) - std::conj(lambda(k))))) {
          partner = l;
        }
      }
      modes.push_back({std::abs(lambda(k)), k, partner});
    } else if (lambda(k).imag() == 0.0) {
      real.push_back(k);
    }
  }
  std::sort(real.begin(), real.end(),
            [&](int a, int b) { return std::abs(lambda(a)) < std::abs(lambda(b)); });
  for (std::size_t i = 0; i + 1 < real.size(); i += 2) {
    const double product = lambda(real[i]).real() * lambda(real[i + 1]).real();
    modes.push_back({std::sqrt(std::max(product, 0.0)), real[i], real[i + 1]});
  }
  if (modes.size() != 2) {
    throw std::runtime_error(
        "the state-space eigenvalues of the damped system do not form two modes");
  }
  std::stable_sort(modes.begin(), modes.end(),
                   [](const Mode& a, const Mode& b) { return a.omega < b.omega; });

  for (int j = 0; j < 2; ++j) {
    const Mode& mode = modes[static_cast<std::size_t>(j)];
    const Complex first = lambda(mode.first);
    const Complex second = lambda(mode.second);
    d.eigenvalues(2 * j) = first;
    d.eigenvalues(2 * j + 1) = second;
    d.eigenvectors.col(2 * j) = vectors.col(mode.first);
    d.eigenvectors.col(2 * j + 1) = vectors.col(mode.second);
    const bool over = first.imag() == 0.0;
    d.overdamped.at(static_cast<std::size_t>(j)) = over;
    d.omega(j) = mode.omega;
    // For a pair -2 Re(lambda) = -(lambda + conj lambda): one formula for both.
    d.damping_ratio(j) = mode.omega > 0.0 ? -(first.real() + second.real()) / (2.0 * mode.omega)
                                          : std::numeric_limits<double>::quiet_NaN();
    d.damped_omega(j) = over ? 0.0 : first.imag();
    d.shapes.col(j) = normalised_shape(vectors.col(mode.first).head<2>());
  }
  const Eigen::Matrix4cd vectors_by_mode = d.eigenvectors;
  d.diagonalisable = vectors_by_mode.partialPivLu().rcond() > kMinEigenvectorRcond;
  return d;
}

// One mode of the state-space solution, for merging blocks.
struct BlockMode {
  double omega;
  Complex first, second;          // eigenvalues
  Eigen::VectorXcd first_vector;  // in the whole state
  Eigen::VectorXcd second_vector;
  double damping_ratio, damped_omega;
  bool overdamped;
  Eigen::VectorXcd shape;  // q part, normalised
};

// phi's mode of the spherical system, I phi'' + c_theta phi' + m1 g L phi
// = 0, as planar_damped_modes groups a mode; its vectors embedded in the
// spherical state. Sets *diagonalisable.
BlockMode phi_damped_mode(const Parameters& p, bool* diagonalisable) {
  BlockMode m;
  Eigen::Vector2cd v1, v2;
  if (!is_damped(p)) {
    const double w = std::sqrt(phi_stiffness(p) / pivot_inertia(p));
    m.omega = w;
    m.first = Complex(0.0, w);
    m.second = Complex(0.0, -w);
    v1 = Eigen::Vector2cd(1.0, m.first).normalized();
    v2 = Eigen::Vector2cd(1.0, m.second).normalized();
    m.damping_ratio = w > 0.0 ? 0.0 : std::numeric_limits<double>::quiet_NaN();
    m.damped_omega = w;
    m.overdamped = false;
    *diagonalisable = w > 0.0;
  } else {
    const Eigen::EigenSolver<Eigen::Matrix2d> solver(phi_state_matrix(p));
    if (solver.info() != Eigen::Success) {
      throw std::runtime_error("the state-space eigenproblem of phi's mode did not converge");
    }
    int a = 0, b = 1;
    const Eigen::Vector2cd lambda = solver.eigenvalues();
    if (lambda(0).imag() != 0.0 || lambda(1).imag() != 0.0) {
      if (lambda(0).imag() < lambda(1).imag()) std::swap(a, b);
      m.omega = std::abs(lambda(a));
      m.overdamped = false;
    } else {
      if (std::abs(lambda(1)) < std::abs(lambda(0))) std::swap(a, b);
      m.omega = std::sqrt(std::max(lambda(a).real() * lambda(b).real(), 0.0));
      m.overdamped = true;
    }
    m.first = lambda(a);
    m.second = lambda(b);
    v1 = solver.eigenvectors().col(a);
    v2 = solver.eigenvectors().col(b);
    m.damping_ratio = m.omega > 0.0 ? -(m.first.real() + m.second.real()) / (2.0 * m.omega)
                                    : std::numeric_limits<double>::quiet_NaN();
    m.damped_omega = m.overdamped ? 0.0 : m.first.imag();
    Eigen::Matrix2cd vectors;
    vectors << v1, v2;
    *diagonalisable = vectors.partialPivLu().rcond() > kMinEigenvectorRcond;
  }
  m.first_vector = Eigen::VectorXcd::Zero(6);
  m.second_vector = Eigen::VectorXcd::Zero(6);
  for (int r = 0; r < 2; ++r) {
    m.first_vector(kPhiInBall[r]) = v1(r);
    m.second_vector(kPhiInBall[r]) = v2(r);
  }
  m.shape = Eigen::VectorXcd::Zero(3);
  m.shape(1) = 1.0;
  return m;
}

// The spherical system's state-space modes: the planar pair's and phi's,
// the 6 x 6 matrix being block-diagonal.
DampedModes solve_ball_damped_modes(const Parameters& p) {
  const DampedModes planar = solve_planar_damped_modes(planar_part(p));
  std::vector<BlockMode> modes;
  for (int j = 0; j < 2; ++j) {
    BlockMode m;
    m.omega = planar.omega(j);
    m.first = planar.eigenvalues(2 * j);
    m.second = planar.eigenvalues(2 * j + 1);
    m.first_vector = Eigen::VectorXcd::Zero(6);
    m.second_vector = Eigen::VectorXcd::Zero(6);
    for (int r = 0; r < 4; ++r) {
      m.first_vector(kPlanarInBall[r]) = planar.eigenvectors(r, 2 * j);
      m.second_vector(kPlanarInBall[r]) = planar.eigenvectors(r, 2 * j + 1);
    }
    m.damping_ratio = planar.damping_ratio(j);
    m.damped_omega = planar.damped_omega(j);
    m.overdamped = planar.overdamped[static_cast<std::size_t>(j)];
    m.shape = Eigen::VectorXcd::Zero(3);
    m.shape(0) = planar.shapes(0, j);
    m.shape(2) = planar.shapes(1, j);
    modes.push_back(m);
  }
  bool phi_diagonalisable = true;
  modes.push_back(phi_damped_mode(p, &phi_diagonalisable));
  std::stable_sort(modes.begin(), modes.end(),
                   [](const BlockMode& a, const BlockMode& b) { return a.omega < b.omega; });

  DampedModes d;
  d.damping = linear_damping_matrix(p);
  d.state_matrix = state_matrix(p);
  d.eigenvalues.resize(6);
  d.eigenvectors.resize(6, 6);
  d.omega.resize(3);
  d.damping_ratio.resize(3);
  d.damped_omega.resize(3);
  d.overdamped.assign(3, false);
  d.shapes.resize(3, 3);
  for (int j = 0; j < 3; ++j) {
    const BlockMode& m = modes[static_cast<std::size_t>(j)];
    d.eigenvalues(2 * j) = m.first;
    d.eigenvalues(2 * j + 1) = m.second;
    d.eigenvectors.col(2 * j) = m.first_vector;
    d.eigenvectors.col(2 * j + 1) = m.second_vector;
    d.omega(j) = m.omega;
    d.damping_ratio(j) = m.damping_ratio;
    d.damped_omega(j) = m.damped_omega;
    d.overdamped[static_cast<std::size_t>(j)] = m.overdamped;
    d.shapes.col(j) = m.shape;
  }
  d.diagonalisable = planar.diagonalisable && phi_diagonalisable;
  return d;
}

Eigen::Matrix2cd planar_receptance(const Parameters& p, double omega);

// The planar system's response (the arithmetic of 4 x 4 matrices).
DampedResponse planar_damped_response(const Parameters& p, const PlanarState& s0) {
  DampedResponse r;
  r.modes = solve_planar_damped_modes(p);
  Eigen::Vector4cd steady_amplitude = Eigen::Vector4cd::Zero();
  if (is_forced(p)) {
    r.forcing_omega = p.Omega;
    const Eigen::Vector2cd q =
        planar_receptance(p, p.Omega) * forcing_amplitudes(p).cast<Complex>();
    steady_amplitude << q, Complex(0.0, p.Omega) * q;
  }
  r.steady_amplitude = steady_amplitude;
  const Eigen::Vector4d z0(s0.theta, s0.x, s0.thetadot, s0.xdot);
  // z_ss(0) = Im(Z).
  const Eigen::Vector4d offset = z0 - steady_amplitude.imag();
  r.initial_offset = offset;
  if (r.modes.diagonalisable) {
    const Eigen::Matrix4cd vectors = r.modes.eigenvectors;
    const Eigen::Vector4cd c = vectors.partialPivLu().solve(offset.cast<Complex>());
    Eigen::Matrix4cd transient;
    for (int k = 0; k < 4; ++k) transient.col(k) = vectors.col(k) * c(k);
    r.transient = transient;
  } else {
    r.transient = Eigen::Matrix4cd::Zero();
  }
  return r;
}

DampedResponse ball_damped_response(const Parameters& p, const State& s0) {
  DampedResponse r;
  r.modes = solve_ball_damped_modes(p);
  r.steady_amplitude = Eigen::VectorXcd::Zero(6);
  if (is_forced(p)) {
    r.forcing_omega = p.Omega;
    const Eigen::VectorXcd q =
        receptance(p, p.Omega) * linear_forcing_amplitudes(p).cast<Complex>();
    r.steady_amplitude << q, Complex(0.0, p.Omega) * q;
  }
  Eigen::VectorXd z0(6);
  for (int i = 0; i < 6; ++i) z0(i) = s0[static_cast<std::size_t>(i)];
  r.initial_offset = z0 - r.steady_amplitude.imag();
  if (r.modes.diagonalisable) {
    const Eigen::VectorXcd c =
        r.modes.eigenvectors.partialPivLu().solve(r.initial_offset.cast<Complex>());
    r.transient.resize(6, 6);
    for (int k = 0; k < 6; ++k) r.transient.col(k) = r.modes.eigenvectors.col(k) * c(k);
  } else {
    r.transient = Eigen::MatrixXcd::Zero(6, 6);
  }
  return r;
}

// z(t) of a response of Z / 2 coordinates, on fixed-size copies (the planar
// system's arithmetic is that of 4 x 4 matrices).
template <int Z>
State damped_state(const DampedResponse& r, double t) {
  using VecZ = Eigen::Matrix<double, Z, 1>;
  using VecZc = Eigen::Matrix<Complex, Z, 1>;
  constexpr int kModes = Z / 2;
  const DampedModes& modes = r.modes;
  VecZ z;
  if (modes.diagonalisable) {
    const Eigen::Matrix<Complex, Z, Z> transient = r.transient;
    const VecZc eigenvalues = modes.eigenvalues;
    VecZc sum = VecZc::Zero();
    for (int j = 0; j < kModes; ++j) {
      const int a = 2 * j;
      if (modes.overdamped.at(static_cast<std::size_t>(j))) {
        sum += transient.col(a) * std::exp(eigenvalues(a) * t) +
               transient.col(a + 1) * std::exp(eigenvalues(a + 1) * t);
      } else {
        // The conjugate member's term is the conjugate of this one.
        sum += 2.0 * transient.col(a) * std::exp(eigenvalues(a) * t);
      }
    }
    z = sum.real();
  } else {
    const Eigen::Matrix<double, Z, Z> a = modes.state_matrix;
    const VecZ offset = r.initial_offset;
    z = (a * t).exp() * offset;
  }
  VecZ ss = VecZ::Zero();
  if (r.forcing_omega != 0.0) {
    const VecZc amplitude = r.steady_amplitude;
    ss = (amplitude * std::exp(Complex(0.0, r.forcing_omega * t))).imag();
  }
  State out(kModes);
  for (int i = 0; i < Z; ++i) out[static_cast<std::size_t>(i)] = z(i) + ss(i);
  return out;
}

}  // namespace

DampedModes solve_damped_modes(const Parameters& p) {
  return is_ball(p) ? solve_ball_damped_modes(p) : solve_planar_damped_modes(p);
}

DampedResponse damped_response(const Parameters& p, const State& s0) {
  return is_ball(p) ? ball_damped_response(p, s0) : planar_damped_response(p, planar_state(s0));
}

State DampedResponse::steady_state_at(double t) const {
  const std::size_t n = static_cast<std::size_t>(initial_offset.size() / 2);
  State out(n);
  if (forcing_omega == 0.0) return out;
  const Eigen::VectorXcd z = steady_amplitude * std::exp(Complex(0.0, forcing_omega * t));
  for (std::size_t i = 0; i < 2 * n; ++i) out[i] = z(static_cast<Eigen::Index>(i)).imag();
  return out;
}

State DampedResponse::state(double t) const {
  return initial_offset.size() == 4 ? damped_state<4>(*this, t) : damped_state<6>(*this, t);
}

namespace {

template <int N>
Eigen::VectorXd fixed_modal_coordinates(const ModalSolution& modes, const Eigen::VectorXd& q) {
  const Eigen::Matrix<double, N, N> shapes = modes.shapes;
  const Eigen::Matrix<double, N, 1> v = q;
  // Solved into a fixed-size vector: the planar system's arithmetic (a
  // dynamic destination takes other kernels, and other signs of zero).
  const Eigen::Matrix<double, N, 1> eta = shapes.partialPivLu().solve(v);
  return eta;
}

template <int N>
State modal_sum(const ModalResponse& r, double t) {
  const Eigen::Matrix<double, 2 * N, 1> eta = r.modal_state(t);
  const Eigen::Matrix<double, N, N> shapes = r.modes.shapes;
  const Eigen::Matrix<double, N, 1> q = shapes * eta.template head<N>();
  const Eigen::Matrix<double, N, 1> qdot = shapes * eta.template tail<N>();
  State out(N);
  for (int i = 0; i < N; ++i) {
    out.q(static_cast<std::size_t>(i)) = q(i);
    out.qdot(static_cast<std::size_t>(i)) = qdot(i);
  }
  return out;
}

}  // namespace

Eigen::VectorXd modal_coordinates(const ModalSolution& modes, const Eigen::VectorXd& q) {
  return modes.count() == 2 ? fixed_modal_coordinates<2>(modes, q)
                            : fixed_modal_coordinates<3>(modes, q);
}

Eigen::Vector2d modal_coordinates(const ModalSolution& modes, double theta, double x) {
  return fixed_modal_coordinates<2>(modes, Eigen::Vector2d(theta, x));
}

ModalResponse linear_response(const Parameters& p, const State& s0) {
  ModalResponse r;
  r.modes = solve_modes(p);
  const int n = r.modes.count();
  Eigen::VectorXd q0(n), qdot0(n);
  for (int i = 0; i < n; ++i) {
    q0(i) = s0.q(static_cast<std::size_t>(i));
    qdot0(i) = s0.qdot(static_cast<std::size_t>(i));
  }
  const Eigen::VectorXd eta0 = modal_coordinates(r.modes, q0);
  const Eigen::VectorXd etadot0 = modal_coordinates(r.modes, qdot0);
  r.cos_coefficient.resize(n);
  r.sin_coefficient.resize(n);
  r.amplitude.resize(n);
  r.phase.resize(n);
  for (int i = 0; i < n; ++i) {
    const double w = r.modes.omega(i);
    r.cos_coefficient(i) = eta0(i);
    if (w > 0.0) {
      r.sin_coefficient(i) = etadot0(i) / w;
      r.amplitude(i) = std::hypot(eta0(i), r.sin_coefficient(i));
      // A cos(wt) + B sin(wt) = R cos(wt + psi) with psi = atan2(-B, A).
      // (+ 0.0 turns atan2's -0 for B = 0 into 0.)
      r.phase(i) = r.amplitude(i) == 0.0 ? 0.0 : std::atan2(-r.sin_coefficient(i), eta0(i)) + 0.0;
    } else {
      r.sin_coefficient(i) = etadot0(i);
      r.amplitude(i) = std::numeric_limits<double>::quiet_NaN();
      r.phase(i) = std::numeric_limits<double>::quiet_NaN();
    }
  }
  if (is_damped(p) || is_forced(p)) r.damped = damped_response(p, s0);
  return r;
}

Eigen::VectorXd ModalResponse::modal_state(double t) const {
  const int n = modes.count();
  Eigen::VectorXd out(2 * n);  // eta_1, ..., eta_n, etadot_1, ..., etadot_n
  for (int i = 0; i < n; ++i) {
    const double w = modes.omega(i);
    const double a = cos_coefficient(i);
    const double b = sin_coefficient(i);
    if (w > 0.0) {
      const double c = std::cos(w * t);
      const double s = std::sin(w * t);
      out(i) = a * c + b * s;
      out(i + n) = w * (b * c - a * s);
    } else {
      out(i) = a + b * t;
      out(i + n) = b;
    }
  }
  return out;
}

State ModalResponse::state(double t) const {
  if (damped) return damped->state(t);
  return modes.count() == 2 ? modal_sum<2>(*this, t) : modal_sum<3>(*this, t);
}

ModalResponse::Terms ModalResponse::terms() const {
  const int n = modes.count();
  Terms t;
  t.cos.resize(2 * n, n);
  t.sin.resize(2 * n, n);
  for (int i = 0; i < n; ++i) {
    const double w = modes.omega(i);
    const double a = cos_coefficient(i);
    const double b = sin_coefficient(i);
    for (int row = 0; row < n; ++row) {
      const double phi = modes.shapes(row, i);
      t.cos(row, i) = phi * a;
      t.sin(row, i) = phi * b;
      // d/dt (A cos wt + B sin wt) = w B cos wt - w A sin wt; for w = 0 the
      // rate of A + B t is the constant B.
      t.cos(row + n, i) = w > 0.0 ? phi * w * b : phi * b;
      t.sin(row + n, i) = -phi * w * a;
    }
  }
  return t;
}

namespace {

Eigen::Matrix2cd planar_receptance(const Parameters& p, double omega) {
  using C = std::complex<double>;
  const Eigen::Matrix2cd dynamic =
      (stiffness_matrix(p) - omega * omega * mass_matrix(p)).cast<C>() +
      C(0.0, omega) * damping_matrix(p).cast<C>();
  const C det = dynamic.determinant();
  const double scale = dynamic.cwiseAbs().maxCoeff();
  if (!(std::abs(det) > 1e-14 * scale * scale)) {
    throw InputError(fmt::format(
        "the linearised system has no steady state at Omega = {} rad/s: it is undamped and "
        "forced at a natural frequency",
        omega));
  }
  return dynamic.inverse();
}

}  // namespace

Eigen::MatrixXcd receptance(const Parameters& p, double omega) {
  if (!is_ball(p)) return planar_receptance(p, omega);
  // Block-diagonal: the planar pair's and phi's, each inverted as the planar
  // system's (the planar part's numbers are its own).
  const Eigen::Matrix2cd planar = planar_receptance(planar_part(p), omega);
  const Complex phi = Complex(phi_stiffness(p) - omega * omega * pivot_inertia(p), 0.0) +
                      Complex(0.0, omega) * p.c_theta;
  if (!(std::abs(phi) > 1e-14 * std::abs(phi_stiffness(p)))) {
    throw InputError(fmt::format(
        "the linearised system has no steady state at Omega = {} rad/s: it is undamped and "
        "forced at a natural frequency (phi's)",
        omega));
  }
  Eigen::MatrixXcd h = Eigen::MatrixXcd::Zero(3, 3);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c)
      h(kPlanarCoordinateInBall[r], kPlanarCoordinateInBall[c]) = planar(r, c);
  }
  h(1, 1) = 1.0 / phi;
  return h;
}

SteadyState steady_state(const Parameters& p, double omega) {
  // Im(z e^(i w t)) = |z| sin(w t + arg z). (+ 0.0 turns a phase of -0 into 0.)
  auto harmonic = [](std::complex<double> z) {
    if (std::abs(z) == 0.0) return Harmonic{0.0, 0.0};
    const double phase = std::arg(z);  // in [-pi, pi]
    return Harmonic{std::abs(z), phase <= -std::numbers::pi ? std::numbers::pi : phase + 0.0};
  };
  SteadyState out;
  if (!is_ball(p)) {
    const Eigen::Vector2cd response =
        planar_receptance(p, omega) * forcing_amplitudes(p).cast<std::complex<double>>();
    out.theta = harmonic(response(0));
    out.x = harmonic(response(1));
    out.coordinates = {out.theta, out.x};
    return out;
  }
  const Eigen::VectorXcd response =
      receptance(p, omega) * linear_forcing_amplitudes(p).cast<std::complex<double>>();
  for (Eigen::Index i = 0; i < response.size(); ++i)
    out.coordinates.push_back(harmonic(response(i)));
  out.theta = out.coordinates.front();
  out.x = out.coordinates.back();
  return out;
}

}  // namespace modalbench
