#include "core/modal.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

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

Eigen::Vector2d modal_coordinates(const ModalSolution& modes, double theta, double x) {
  return modes.shapes.partialPivLu().solve(Eigen::Vector2d(theta, x));
}

ModalResponse linear_response(const Parameters& p, const State& s0) {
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

State ModalResponse::state(double t) const {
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
