// Accuracy metrics of docs/model.md (how accuracy is measured): errors
// against a reference at the trajectory's own times, energy drift, and the
// natural frequencies and numerical damping measured from a trajectory by
// modal projection.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/modal.h"
#include "core/model.h"

namespace modalbench {

/// A sampled trajectory: states at increasing times, all of one system's
/// coordinates.
struct Trajectory {
  std::vector<double> t;
  std::vector<State> q;
};

/// One value per value of the system's State, positions then rates (theta,
/// x, thetadot, xdot for the planar system), named by value_names.
using PerCoordinate = std::vector<double>;

/// The names of a State's values in order, positions then rates: theta, x,
/// thetadot, xdot for the hinge; theta, phi, x, thetadot, phidot, xdot for
/// the ball joint.
std::vector<std::string> value_names(const Parameters& p);

/// The planar system's value_names, in PerCoordinate order.
inline constexpr std::array<const char*, 4> kCoordinateNames = {"theta", "x", "thetadot", "xdot"};

/// Each value's error statistics; every member has one value per State
/// value of the trajectories compared (trajectory_errors sizes them). A
/// default ErrorStats holds the planar system's four values, all 0.
struct ErrorStats {
  PerCoordinate rms = planar_zeros();             ///< root mean square of (trajectory - reference)
  PerCoordinate max = planar_zeros();             ///< largest |trajectory - reference|
  PerCoordinate rms_normalized = planar_zeros();  ///< rms / peak |reference|
  PerCoordinate max_normalized = planar_zeros();  ///< max / peak |reference|
  PerCoordinate peak = planar_zeros();            ///< peak |reference| of each coordinate

 private:
  static PerCoordinate planar_zeros() { return PerCoordinate(kCoordinateNames.size(), 0.0); }
};

/// Errors of `trajectory` against `reference`, sampled at the same times.
ErrorStats trajectory_errors(const Trajectory& trajectory, const Trajectory& reference);

struct EnergyDrift {
  double final_value = 0.0;  ///< (E(t_end) - E(0)) / E(0), or against the reference's E
  double max_abs = 0.0;      ///< max |E(t) - E(0)| / E(0), or against the reference's E
};

/// Relative energy drift of the trajectory, E = T + U on its own states
/// (absolute, in J, when E(0) = 0).
EnergyDrift energy_drift(const Parameters& p, const Trajectory& trajectory);

/// The energy error of a damped or forced system, whose energy is not
/// conserved: E of the trajectory minus E of `reference` at the same times,
/// over E(0) (over the reference's largest E when E(0) = 0, a system started
/// at rest; in J if that is 0 too).
EnergyDrift energy_error(const Parameters& p, const Trajectory& trajectory,
                         const Trajectory& reference);

/// Frequencies, amplitudes and growth rates of the modal coordinates, one
/// value per mode.
struct ModalFit {
  Eigen::VectorXd omega;      ///< rad/s; NaN where a mode is absent or static
  Eigen::VectorXd amplitude;  ///< of each modal coordinate's own mode, mid-horizon
  /// Growth rate of each mode's amplitude, 1/s (negative: numerical
  /// damping, positive: numerical excitation); NaN where not measurable.
  Eigen::VectorXd growth_rate;
};

/// Each mode's damping ratio as the fit measures it, -growth_rate / omega
/// (NaN where the fit has none).
Eigen::VectorXd damping_ratio(const ModalFit& fit);

/// Projects the trajectory onto the modal coordinates (eta = Phi^-1 q) and
/// fits each with sinusoids at every mode's frequency: least squares at a
/// scan of frequencies around the eigen-solution's, Brent's method, then
/// Gauss-Newton on a damped sinusoid e^(sigma t) (a cos wt + b sin wt) for
/// the growth rate. Accurate to ~1e-9 relative on a clean signal of a few
/// periods, growing or decaying; a trajectory is decimated to at most
/// `max_samples` samples.
ModalFit fit_modes(const ModalSolution& modes, const Trajectory& trajectory,
                   std::size_t max_samples = 4096);

/// The swing plane's mean precession rate over the trajectory, rad/s: the
/// least-squares slope of swing_plane_azimuth (core/spherical.h), unwrapped
/// modulo pi, against time (positive: counter-clockwise seen from above).
/// NaN for a planar trajectory or fewer than 2 samples.
double precession_rate(const Parameters& p, const Trajectory& trajectory);

}  // namespace modalbench
