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
  return theta == 0.0 ? std::numeric_limits<double>::infinity() : shapes(1, i) / theta;
}

ModalSolution solve_modes(const Parameters& p) {
  ModalSolution s;
  s.mass = mass_matrix(p);
  s.stiffness = stiffness_matrix(p);
  const Eigen::Matrix2d& m = s.mass;
  const Eigen::Matrix2d& k = s.stiffness;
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

Eigen::Matrix4d state_matrix(const Parameters& p) {
  const Eigen::Matrix2d m_inv = mass_matrix(p).inverse();
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
  a.topRightCorner<2, 2>() = Eigen::Matrix2d::Identity();
  a.bottomLeftCorner<2, 2>() = -m_inv * stiffness_matrix(p);
  a.bottomRightCorner<2, 2>() = -m_inv * damping_matrix(p);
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

DampedModes solve_damped_modes(const Parameters& p) {
  DampedModes d;
  d.damping = damping_matrix(p);
  d.state_matrix = state_matrix(p);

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

  const Eigen::EigenSolver<Eigen::Matrix4d> solver(d.state_matrix);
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
  d.diagonalisable = d.eigenvectors.partialPivLu().rcond() > kMinEigenvectorRcond;
  return d;
}

DampedResponse damped_response(const Parameters& p, const PlanarState& s0) {
  DampedResponse r;
  r.modes = solve_damped_modes(p);
  r.steady_amplitude.setZero();
  if (is_forced(p)) {
    r.forcing_omega = p.Omega;
    const Eigen::Vector2cd q = receptance(p, p.Omega) * forcing_amplitudes(p).cast<Complex>();
    r.steady_amplitude << q, Complex(0.0, p.Omega) * q;
  }
  const Eigen::Vector4d z0(s0.theta, s0.x, s0.thetadot, s0.xdot);
  // z_ss(0) = Im(Z).
  r.initial_offset = z0 - r.steady_amplitude.imag();
  if (r.modes.diagonalisable) {
    const Eigen::Vector4cd c =
        r.modes.eigenvectors.partialPivLu().solve(r.initial_offset.cast<Complex>());
    for (int k = 0; k < 4; ++k) r.transient.col(k) = r.modes.eigenvectors.col(k) * c(k);
  } else {
    r.transient.setZero();
  }
  return r;
}

PlanarState DampedResponse::steady_state_at(double t) const {
  if (forcing_omega == 0.0) return {};
  const Eigen::Vector4d z = (steady_amplitude * std::exp(Complex(0.0, forcing_omega * t))).imag();
  return {z(0), z(1), z(2), z(3)};
}

PlanarState DampedResponse::state(double t) const {
  Eigen::Vector4d z;
  if (modes.diagonalisable) {
    Eigen::Vector4cd sum = Eigen::Vector4cd::Zero();
    for (int j = 0; j < 2; ++j) {
      const int a = 2 * j;
      if (modes.overdamped.at(static_cast<std::size_t>(j))) {
        sum += transient.col(a) * std::exp(modes.eigenvalues(a) * t) +
               transient.col(a + 1) * std::exp(modes.eigenvalues(a + 1) * t);
      } else {
        // The conjugate member's term is the conjugate of this one.
        sum += 2.0 * transient.col(a) * std::exp(modes.eigenvalues(a) * t);
      }
    }
    z = sum.real();
  } else {
    z = (modes.state_matrix * t).exp() * initial_offset;
  }
  const PlanarState ss = steady_state_at(t);
  return {z(0) + ss.theta, z(1) + ss.x, z(2) + ss.thetadot, z(3) + ss.xdot};
}

Eigen::Vector2d modal_coordinates(const ModalSolution& modes, double theta, double x) {
  return modes.shapes.partialPivLu().solve(Eigen::Vector2d(theta, x));
}

ModalResponse linear_response(const Parameters& p, const PlanarState& s0) {
  ModalResponse r;
  r.modes = solve_modes(p);
  const Eigen::Vector2d eta0 = modal_coordinates(r.modes, s0.theta, s0.x);
  const Eigen::Vector2d etadot0 = modal_coordinates(r.modes, s0.thetadot, s0.xdot);
  for (int i = 0; i < 2; ++i) {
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

Eigen::Vector4d ModalResponse::modal_state(double t) const {
  Eigen::Vector4d out;  // eta_1, eta_2, etadot_1, etadot_2
  for (int i = 0; i < 2; ++i) {
    const double w = modes.omega(i);
    const double a = cos_coefficient(i);
    const double b = sin_coefficient(i);
    if (w > 0.0) {
      const double c = std::cos(w * t);
      const double s = std::sin(w * t);
      out(i) = a * c + b * s;
      out(i + 2) = w * (b * c - a * s);
    } else {
      out(i) = a + b * t;
      out(i + 2) = b;
    }
  }
  return out;
}

PlanarState ModalResponse::state(double t) const {
  if (damped) return damped->state(t);
  const Eigen::Vector4d eta = modal_state(t);
  const Eigen::Vector2d q = modes.shapes * eta.head<2>();
  const Eigen::Vector2d qdot = modes.shapes * eta.tail<2>();
  return {q(0), q(1), qdot(0), qdot(1)};
}

ModalResponse::Terms ModalResponse::terms() const {
  Terms t;
  for (int i = 0; i < 2; ++i) {
    const double w = modes.omega(i);
    const double a = cos_coefficient(i);
    const double b = sin_coefficient(i);
    for (int row = 0; row < 2; ++row) {
      const double phi = modes.shapes(row, i);
      t.cos(row, i) = phi * a;
      t.sin(row, i) = phi * b;
      // d/dt (A cos wt + B sin wt) = w B cos wt - w A sin wt; for w = 0 the
      // rate of A + B t is the constant B.
      t.cos(row + 2, i) = w > 0.0 ? phi * w * b : phi * b;
      t.sin(row + 2, i) = -phi * w * a;
    }
  }
  return t;
}

Eigen::Matrix2cd receptance(const Parameters& p, double omega) {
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

SteadyState steady_state(const Parameters& p, double omega) {
  const Eigen::Vector2cd response =
      receptance(p, omega) * forcing_amplitudes(p).cast<std::complex<double>>();
  // Im(z e^(i w t)) = |z| sin(w t + arg z). (+ 0.0 turns a phase of -0 into 0.)
  auto harmonic = [](std::complex<double> z) {
    if (std::abs(z) == 0.0) return Harmonic{0.0, 0.0};
    const double phase = std::arg(z);  // in [-pi, pi]
    return Harmonic{std::abs(z), phase <= -std::numbers::pi ? std::numbers::pi : phase + 0.0};
  };
  return {harmonic(response(0)), harmonic(response(1))};
}

}  // namespace modalbench
