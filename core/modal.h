// The eigen-solution of the linearised model M q'' + K q = 0 (docs/model.md,
// paper section 4): natural frequencies, mode shapes, and the modal response
// to any initial positions and velocities; and the exact solution of the
// damped, forced linear system M q'' + C q' + K q = f sin(Omega t) in state
// space (docs/model.md, section 8).
#pragma once

#include <array>
#include <complex>
#include <optional>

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

/// The eigen-solution of the damped linear system in state space, z = (q, q'):
///   z' = A z,  A = [[0, I], [-M^-1 K, -M^-1 C]].
/// Its four eigenvalues form two modes. An underdamped mode is a conjugate
/// pair lambda = -zeta omega +- i omega_d; an overdamped one two real
/// eigenvalues lambda_a, lambda_b, for which omega = sqrt(lambda_a lambda_b)
/// and zeta = -(lambda_a + lambda_b) / (2 omega) >= 1 (the one-degree-of-
/// freedom relations, which the pair satisfies too) and omega_d = 0. Modes
/// are ordered by omega ascending.
struct DampedModes {
  Eigen::Matrix2d damping;       ///< C = diag(c_theta, c_x)
  Eigen::Matrix4d state_matrix;  ///< A
  /// lambda_k, 1/s: mode 1's two, then mode 2's; of a pair the member with
  /// Im > 0 first, of two real ones the smaller |lambda| first.
  Eigen::Vector4cd eigenvalues;
  /// The state-space eigenvectors, column k for eigenvalues(k), as Eigen
  /// returns them (unit norm).
  Eigen::Matrix4cd eigenvectors;
  Eigen::Vector2d omega;             ///< omega_j = |lambda_j| (pair), rad/s
  Eigen::Vector2d damping_ratio;     ///< zeta_j = -Re(lambda_j) / |lambda_j|; NaN if omega_j = 0
  Eigen::Vector2d damped_omega;      ///< omega_dj = Im(lambda_j) >= 0, rad/s (0 if overdamped)
  std::array<bool, 2> overdamped{};  ///< the mode's eigenvalues are real
  /// Complex mode shapes as columns (1, x/theta) of the first eigenvalue of
  /// each mode (its q part); (0, 1) for a mode without theta.
  Eigen::Matrix2cd shapes;
  /// False when A has no basis of eigenvectors (a repeated eigenvalue: a
  /// critically damped mode, or the free cart of k = 0 without cart
  /// damping); the response then uses the matrix exponential itself.
  bool diagonalisable = true;
};

/// The state-space matrix of the linearised system, z = (q, q'):
/// A = [[0, I], [-M^-1 K, -M^-1 C]], so that z' = A z + (0, M^-1 f sin(Omega t)).
Eigen::Matrix4d state_matrix(const Parameters& p);

/// Solves the state-space eigenproblem with Eigen's EigenSolver. For an
/// undamped system the eigenvalues are +-i omega_i of solve_modes exactly
/// (zeta = 0, omega_d = omega).
DampedModes solve_damped_modes(const Parameters& p);

/// The exact response of the damped, forced linear system (transient plus
/// steady state): z(t) = exp(A t) (z0 - z_ss(0)) + z_ss(t), with
/// z_ss(t) = Im(Z e^(i Omega t)), Z = (H(Omega) f, i Omega H(Omega) f).
struct DampedResponse {
  DampedModes modes;
  /// exp(A t) d = sum_k terms(k) e^(lambda_k t), d = z0 - z_ss(0): column k is
  /// v_k c_k, (c_k) = V^-1 d (unused when not diagonalisable).
  Eigen::Matrix4cd transient;
  Eigen::Vector4d initial_offset;     ///< d = z0 - z_ss(0)
  double forcing_omega = 0.0;         ///< Omega, rad/s (0 when unforced)
  Eigen::Vector4cd steady_amplitude;  ///< Z (zero when unforced)

  /// z(t) as (theta, x, thetadot, xdot).
  PlanarState state(double t) const;
  /// The steady state z_ss(t) alone.
  PlanarState steady_state_at(double t) const;
};

/// The linear modal response to given initial conditions:
///   q(t) = sum_i phi_i eta_i(t),  eta_i = A_i cos(omega_i t) + B_i sin(omega_i t)
///        = sum_i phi_i R_i cos(omega_i t + psi_i)          (the paper's form).
/// A mode with omega_i = 0 (a free cart, k = 0) drifts: eta_i = A_i + B_i t,
/// and its amplitude and phase are NaN.
///
/// A damped or forced system's response is `damped` (set exactly then):
/// state(t) is its exact solution, while `modes` and the modal coefficients
/// below remain the undamped system's (M, K) decomposition of the initial
/// state, which the modal projection of the metrics uses.
struct ModalResponse {
  ModalSolution modes;
  Eigen::Vector2d cos_coefficient;  ///< A_i, modal coordinate units
  Eigen::Vector2d sin_coefficient;  ///< B_i (for omega_i = 0: the rate)
  Eigen::Vector2d amplitude;        ///< R_i = hypot(A_i, B_i) >= 0
  Eigen::Vector2d phase;            ///< psi_i in (-pi, pi], rad

  /// The modal coordinates eta_i(t) and their rates.
  Eigen::Vector4d modal_state(double t) const;

  /// The damped, forced system's exact response; nullopt for an undamped,
  /// unforced system.
  std::optional<DampedResponse> damped;

  /// q(t) and q'(t): of the damped, forced system when `damped` is set,
  /// else the modal sum above.
  PlanarState state(double t) const;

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

/// The linear response from the initial state s0 (theta in rad) at t = 0.
/// Throws InputError when a forced system has no steady state (undamped and
/// forced at a natural frequency).
ModalResponse linear_response(const Parameters& p, const PlanarState& s0);

/// The damped, forced system's exact response from s0 at t = 0.
DampedResponse damped_response(const Parameters& p, const PlanarState& s0);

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
