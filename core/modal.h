// The eigen-solution of the linearised model M q'' + K q = 0 (docs/model.md,
// paper section 4): natural frequencies, mode shapes, and the modal response
// to any initial positions and velocities; and the exact solution of the
// damped, forced linear system M q'' + C q' + K q = f sin(Omega t) in state
// space (docs/model.md, section 8). q is the system's coordinate list
// (coordinate_names): n = 2 modes for the planar system, 3 for the spherical
// one (docs/model.md, section 10), whose linearisation is the planar (theta,
// x) pair and phi on its own.
#pragma once

#include <complex>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/model.h"

namespace modalbench {

/// The linearised system's matrices in the coordinates' order: M, K, C
/// (n x n) and the forcing's amplitudes f (n): M q'' + C q' + K q = f
/// sin(Omega t). The planar system's are core/model.h's 2 x 2 ones; the
/// spherical one's are block-diagonal, (theta, x) as the planar and phi
/// alone (I phi'' + c_theta phi' + m1 g L phi = 0).
Eigen::MatrixXd linear_mass_matrix(const Parameters& p);
Eigen::MatrixXd linear_stiffness_matrix(const Parameters& p);
Eigen::MatrixXd linear_damping_matrix(const Parameters& p);
Eigen::VectorXd linear_forcing_amplitudes(const Parameters& p);

/// Natural frequencies and mode shapes of the linearised system, n modes
/// (n = coordinate_count(p)) ordered by omega ascending.
struct ModalSolution {
  Eigen::MatrixXd mass;       ///< M, n x n
  Eigen::MatrixXd stiffness;  ///< K, n x n
  /// Coefficients (c_n, ..., c1, c0) of det(K - lambda M) = sum c_j lambda^j.
  std::vector<double> characteristic_polynomial;
  Eigen::VectorXd eigenvalues;   ///< lambda_i = omega_i^2, rad^2/s^2, ascending
  Eigen::VectorXd omega;         ///< omega_i, rad/s
  Eigen::VectorXd frequency_hz;  ///< f_i = omega_i / (2 pi), Hz
  /// Mode shapes as columns, normalised to theta = 1 (the planar (1,
  /// x/theta)); a mode without theta to its first non-zero coordinate 1: the
  /// free cart of k = 0 is (0, 1), the spherical system's phi mode (0, 1, 0).
  Eigen::MatrixXd shapes;

  /// The number of modes (and of coordinates).
  int count() const { return static_cast<int>(omega.size()); }

  /// x/theta of mode i (m/rad), x the last coordinate; infinite for a mode
  /// without theta.
  double ratio(int i) const;
};

/// Solves the generalised eigenproblem K phi = lambda M phi.
ModalSolution solve_modes(const Parameters& p);

/// The eigen-solution of the damped linear system in state space, z = (q, q'):
///   z' = A z,  A = [[0, I], [-M^-1 K, -M^-1 C]].
/// Its 2n eigenvalues form n modes. An underdamped mode is a conjugate
/// pair lambda = -zeta omega +- i omega_d; an overdamped one two real
/// eigenvalues lambda_a, lambda_b, for which omega = sqrt(lambda_a lambda_b)
/// and zeta = -(lambda_a + lambda_b) / (2 omega) >= 1 (the one-degree-of-
/// freedom relations, which the pair satisfies too) and omega_d = 0. Modes
/// are ordered by omega ascending.
struct DampedModes {
  Eigen::MatrixXd damping;       ///< C: diag(c_theta, c_x), diag(c_theta, c_theta, c_x)
  Eigen::MatrixXd state_matrix;  ///< A, 2n x 2n
  /// lambda_k, 1/s: mode 1's two, then mode 2's, ...; of a pair the member
  /// with Im > 0 first, of two real ones the smaller |lambda| first.
  Eigen::VectorXcd eigenvalues;
  /// The state-space eigenvectors, column k for eigenvalues(k), as Eigen
  /// returns them (unit norm).
  Eigen::MatrixXcd eigenvectors;
  Eigen::VectorXd omega;          ///< omega_j = |lambda_j| (pair), rad/s
  Eigen::VectorXd damping_ratio;  ///< zeta_j = -Re(lambda_j) / |lambda_j|; NaN if omega_j = 0
  Eigen::VectorXd damped_omega;   ///< omega_dj = Im(lambda_j) >= 0, rad/s (0 if overdamped)
  std::vector<bool> overdamped;   ///< the mode's eigenvalues are real
  /// Complex mode shapes as columns of the first eigenvalue of each mode (its
  /// q part), normalised as ModalSolution's: (1, x/theta); (0, 1) for a
  /// mode without theta.
  Eigen::MatrixXcd shapes;

  /// The number of modes.
  int count() const { return static_cast<int>(omega.size()); }
  /// False when A has no basis of eigenvectors (a repeated eigenvalue: a
  /// critically damped mode, or the free cart of k = 0 without cart
  /// damping); the response then uses the matrix exponential itself.
  bool diagonalisable = true;
};

/// The state-space matrix of the linearised system, z = (q, q'):
/// A = [[0, I], [-M^-1 K, -M^-1 C]], so that z' = A z + (0, M^-1 f sin(Omega t)).
Eigen::MatrixXd state_matrix(const Parameters& p);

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
  Eigen::MatrixXcd transient;
  Eigen::VectorXd initial_offset;     ///< d = z0 - z_ss(0)
  double forcing_omega = 0.0;         ///< Omega, rad/s (0 when unforced)
  Eigen::VectorXcd steady_amplitude;  ///< Z (zero when unforced)

  /// z(t) as a State (positions, then rates).
  State state(double t) const;
  /// The steady state z_ss(t) alone.
  State steady_state_at(double t) const;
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
  Eigen::VectorXd cos_coefficient;  ///< A_i, modal coordinate units
  Eigen::VectorXd sin_coefficient;  ///< B_i (for omega_i = 0: the rate)
  Eigen::VectorXd amplitude;        ///< R_i = hypot(A_i, B_i) >= 0
  Eigen::VectorXd phase;            ///< psi_i in (-pi, pi], rad

  /// The modal coordinates eta_i(t), then their rates (2n values).
  Eigen::VectorXd modal_state(double t) const;

  /// The damped, forced system's exact response; nullopt for an undamped,
  /// unforced system.
  std::optional<DampedResponse> damped;

  /// q(t) and q'(t): of the damped, forced system when `damped` is set,
  /// else the modal sum above.
  State state(double t) const;

  /// The response written as the paper's eq. 16: rows the positions, then
  /// the rates (theta, x, thetadot, xdot for the planar system); column i
  /// holds the coefficients of cos(omega_i t) and sin(omega_i t). For a mode
  /// with omega_i = 0 the `sin` column multiplies t instead (positions drift
  /// linearly).
  struct Terms {
    Eigen::MatrixXd cos;  ///< 2n x n
    Eigen::MatrixXd sin;  ///< 2n x n
  };
  Terms terms() const;
};

/// The linear response from the initial state s0 (theta in rad) at t = 0.
/// Throws InputError when a forced system has no steady state (undamped and
/// forced at a natural frequency).
ModalResponse linear_response(const Parameters& p, const State& s0);

/// The damped, forced system's exact response from s0 at t = 0.
DampedResponse damped_response(const Parameters& p, const State& s0);

/// Modal coordinates eta = Phi^-1 q of a configuration q (n positions, or n
/// rates).
Eigen::VectorXd modal_coordinates(const ModalSolution& modes, const Eigen::VectorXd& q);

/// The planar system's: modal coordinates of (theta, x).
Eigen::Vector2d modal_coordinates(const ModalSolution& modes, double theta, double x);

/// The receptance (frequency response function) of the linearised system,
/// H(omega) = (K - omega^2 M + i omega C)^-1 (docs/model.md, section 8).
/// Throws InputError where it does not exist (an undamped system forced at a
/// natural frequency).
Eigen::MatrixXcd receptance(const Parameters& p, double omega);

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
  /// Every coordinate's, in the coordinates' order (theta and x among them).
  std::vector<Harmonic> coordinates;
};
SteadyState steady_state(const Parameters& p, double omega);

}  // namespace modalbench
