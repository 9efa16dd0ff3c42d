// The state of any system of docs/model.md as its list of coordinates: the
// generalised positions in the system's own order (the planar system's
// (theta, x), the spherical one's (theta, phi, x)) followed by their rates.
// The harness's interfaces (engines, references, trajectories, metrics,
// files) speak this; each system's equations read it through its own view.
#pragma once

#include <cassert>
#include <cstddef>
#include <initializer_list>
#include <span>

// GCC 12 warns, wrongly, that moving a small_vector may read past its inline
// buffer (-Wstringop-overread on a copy it cannot see is never taken); the
// warning is silenced for the library's own code only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-overread"
#endif
#include <boost/container/small_vector.hpp>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace modalbench {

struct PlanarState;  // core/model.h

class State {
 public:
  /// No coordinates.
  State() = default;
  /// `dof` coordinates, all positions and rates 0.
  explicit State(std::size_t dof) : values_(2 * dof, 0.0) {}
  /// The positions, then the rates: an even number of values.
  State(std::initializer_list<double> values) : values_(values) { assert(values_.size() % 2 == 0); }

  /// The number of coordinates.
  std::size_t dof() const { return values_.size() / 2; }

  double q(std::size_t i) const { return values_[i]; }
  double& q(std::size_t i) { return values_[i]; }
  double qdot(std::size_t i) const { return values_[dof() + i]; }
  double& qdot(std::size_t i) { return values_[dof() + i]; }

  /// Positions then rates, 2 dof() values.
  std::span<const double> values() const { return {values_.data(), values_.size()}; }
  std::span<double> values() { return {values_.data(), values_.size()}; }
  double operator[](std::size_t i) const { return values_[i]; }
  double& operator[](std::size_t i) { return values_[i]; }

  // Every system's first coordinate is theta (the pendulum's swing in the
  // x-z plane, its first hinge's angle) and its last is x (the cart).
  double theta() const { return q(0); }
  double x() const { return q(dof() - 1); }
  double thetadot() const { return qdot(0); }
  double xdot() const { return qdot(dof() - 1); }

  /// The planar system's view, for its equations (core/model.h): throws
  /// std::logic_error unless the state has two coordinates.
  operator PlanarState() const;

  friend bool operator==(const State&, const State&) = default;

 private:
  // Inline up to the spherical system's six values: reading a state back
  // after each step allocates nothing.
  boost::container::small_vector<double, 6> values_;
};

}  // namespace modalbench
