// The eigen-solution of the linearised model M q'' + K q = 0 (docs/model.md,
// paper section 4): natural frequencies, mode shapes, and the modal response
// to any initial positions and velocities.
#pragma once

#include <array>
#include <complex>

#include <Eigen/Core>

#include "core/model.h"

namespace modalbench {

/// Natural frequencies and mode shapes of the linearised system.
struct ModalSolution {
  Eigen::Matrix2d mass;       ///< M
  Eigen::Matrix2d stiffness;  ///< K
  /// Coefficients (c2, c1, c0) of det(K - lambda M) = c2 lambda^2 + c1 lambda + c0.
  std::array<double, 3> characteristic_polynomial{};
  Eigen::Vector2d eigenvalues;   ///< lambda_i = omega_i^2, rad^2/s^2, ascending
  Eigen::Vector2d omega;         ///< omega_i, rad/s
  Eigen::Vector2d frequency_hz;  ///< f_i = omega_i / (2 pi), Hz
  /// Mode shapes as columns phi_i = (1, x/theta). A mode in which the
  /// pendulum does not move at all (k = 0: the free cart) is (0, 1).
  Eigen::Matrix2d shapes;

  /// x/theta of mode i (m/rad); infinite for a mode without theta.
  double ratio(int i) const;
};

/// Solves the generalised eigenproblem K phi = lambda M phi.
ModalSolution solve_modes(const Parameters& p);

/// The linear modal response to given initial conditions:
///   q(t) = sum_i phi_i eta_i(t),  eta_i = A_i cos(omega_i t) + B_i sin(omega_i t)
///        = sum_i phi_i R_i cos(omega_i t + psi_i)          (the paper's form).
/// A mode with omega_i = 0 (a free cart, k = 0) drifts: eta_i = A_i + B_i t,
/// and its amplitude and phase are NaN.
struct ModalResponse {
  ModalSolution modes;
  Eigen::Vector2d cos_coefficient;  ///< A_i, modal coordinate units
  Eigen::Vector2d sin_coefficient;  ///< B_i (for omega_i = 0: the rate)
  Eigen::Vector2d amplitude;        ///< R_i = hypot(A_i, B_i) >= 0
  Eigen::Vector2d phase;            ///< psi_i in (-pi, pi], rad

  /// The modal coordinates eta_i(t) and their rates.
  Eigen::Vector4d modal_state(double t) const;

  /// q(t) and q'(t).
  State state(double t) const;

  /// The response written as the paper's eq. 16: rows theta, x, thetadot,
  /// xdot; column i holds the coefficients of cos(omega_i t) and
  /// sin(omega_i t). For a mode with omega_i = 0 the `sin` column multiplies
  /// t instead (positions drift linearly).
  struct Terms {
    Eigen::Matrix<double, 4, 2> cos;
    Eigen::Matrix<double, 4, 2> sin;
  };
  Terms terms() const;
};

/// The linear response from the initial state s0 (theta in rad).
ModalResponse linear_response(const Parameters& p, const State& s0);

/// Modal coordinates eta = Phi^-1 q of a configuration (theta, x).
Eigen::Vector2d modal_coordinates(const ModalSolution& modes, double theta, double x);

/// The receptance (frequency response function) of the linearised system,
/// H(omega) = (K - omega^2 M + i omega C)^-1 (docs/model.md, section 8).
/// Throws InputError where it does not exist (an undamped system forced at a
/// natural frequency).
Eigen::Matrix2cd receptance(const Parameters& p, double omega);

/// One coordinate's steady-state response to f sin(Omega t):
/// amplitude sin(Omega t + phase).
struct Harmonic {
  double amplitude = 0.0;  ///< rad or m, >= 0
  double phase = 0.0;      ///< rad, in (-pi, pi], relative to sin(Omega t)
};

/// The steady state of the linearised system under the forcing f sin(omega
/// t), f = (T0, F0) of `p`: q_ss(t) = Im(H(omega) f e^(i omega t)).
struct SteadyState {
  Harmonic theta;
  Harmonic x;
};
SteadyState steady_state(const Parameters& p, double omega);

}  // namespace modalbench
