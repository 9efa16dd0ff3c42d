// Accuracy metrics of docs/model.md (how accuracy is measured): errors
// against a reference at the trajectory's own times, energy drift, and the
// natural frequencies and numerical damping measured from a trajectory by
// modal projection.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "core/modal.h"
#include "core/model.h"

namespace modalbench {

/// A sampled trajectory: states at increasing times.
struct Trajectory {
  std::vector<double> t;
  std::vector<PlanarState> q;
};

/// One value per coordinate: theta, x, thetadot, xdot.
using PerCoordinate = std::array<double, 4>;

/// The coordinates' names, in PerCoordinate order.
inline constexpr std::array<const char*, 4> kCoordinateNames = {"theta", "x", "thetadot", "xdot"};

struct ErrorStats {
  PerCoordinate rms{};             ///< root mean square of (trajectory - reference)
  PerCoordinate max{};             ///< largest |trajectory - reference|
  PerCoordinate rms_normalized{};  ///< rms / peak |reference|
  PerCoordinate max_normalized{};  ///< max / peak |reference|
  PerCoordinate peak{};            ///< peak |reference| of each coordinate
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

/// Frequencies, amplitudes and growth rates of the modal coordinates.
struct ModalFit {
  Eigen::Vector2d omega;      ///< rad/s; NaN where a mode is absent or static
  Eigen::Vector2d amplitude;  ///< of each modal coordinate's own mode, mid-horizon
  /// Growth rate of each mode's amplitude, 1/s (negative: numerical
  /// damping, positive: numerical excitation); NaN where not measurable.
  Eigen::Vector2d growth_rate;
};

/// Each mode's damping ratio as the fit measures it, -growth_rate / omega
/// (NaN where the fit has none).
Eigen::Vector2d damping_ratio(const ModalFit& fit);

/// Projects the trajectory onto the modal coordinates (eta = Phi^-1 q) and
/// fits each with sinusoids at both modes' frequencies: least squares at a
/// scan of frequencies around the eigen-solution's, Brent's method, then
/// Gauss-Newton on a damped sinusoid e^(sigma t) (a cos wt + b sin wt) for
/// the growth rate. Accurate to ~1e-9 relative on a clean signal of a few
/// periods, growing or decaying; a trajectory is decimated to at most
/// `max_samples` samples.
ModalFit fit_modes(const ModalSolution& modes, const Trajectory& trajectory,
                   std::size_t max_samples = 4096);

}  // namespace modalbench
