// The nonlinear reference: the equations of motion of docs/model.md (with
// its damping and forcing) integrated by a high-order adaptive method to a
// tolerance far below any engine's error, with dense output so that it can be
// evaluated at any time (engines are compared with it at their own step
// times). Any system: the planar (theta, x), the spherical (theta, phi, x).
#pragma once

#include <cstddef>
#include <vector>

#include <boost/math/interpolators/septic_hermite.hpp>

#include "core/model.h"
#include "core/state.h"

namespace modalbench {

struct ReferenceOptions {
  /// Relative tolerance of the adaptive step; the absolute tolerance is this
  /// times the largest initial state component, so that tiny amplitudes are
  /// resolved as finely as large ones.
  double tolerance = 1e-13;
};

/// An immutable, thread-safe trajectory on [0, t_end]. Copies share storage.
class NonlinearReference {
 public:
  /// Integrates from s0 (coordinate_names(p)) at t = 0 to t_end > 0. Throws
  /// std::invalid_argument for a t_end that is not positive and finite, or
  /// an s0 that is not of the system's coordinates.
  NonlinearReference(const Parameters& p, const State& s0, double t_end,
                     ReferenceOptions options = {});

  /// The state at time t in [0, t_end]; throws std::out_of_range outside.
  State state(double t) const;

  double t_end() const { return t_end_; }
  const Parameters& parameters() const { return p_; }

  /// Number of accepted integrator steps.
  std::size_t steps() const { return steps_; }

  /// Largest |E(t) - E(0) - W(t)| / E(0) over the integrator's nodes, W(t)
  /// the work of the damping and the forcing since 0 (0 without them; in
  /// joules when E(0) = 0, the system at rest).
  double max_relative_energy_error() const { return max_energy_error_; }

 private:
  using Interpolant = boost::math::interpolators::septic_hermite<std::vector<double>>;
  // Built by the constructor's helper before the members are initialised.
  struct Nodes;
  static Nodes integrate(const Parameters& p, const State& s0, double t_end,
                         ReferenceOptions options);
  NonlinearReference(const Parameters& p, double t_end, Nodes&& nodes);
  double energy_balance_error(const std::vector<double>& nodes) const;

  Parameters p_;
  double t_end_;
  std::size_t steps_;
  double max_energy_error_;
  // Each position as a septic Hermite interpolant through (q, q', q'', q''')
  // at every node: 8th order between nodes; rates are their derivatives.
  std::vector<Interpolant> coordinates_;
};

}  // namespace modalbench
