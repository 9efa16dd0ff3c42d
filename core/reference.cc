#include "core/reference.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <boost/math/quadrature/gauss.hpp>
#include <boost/numeric/odeint.hpp>

#include "core/spherical.h"

namespace modalbench {

struct NonlinearReference::Nodes {
  std::vector<double> t;
  // Each coordinate's value and first three time derivatives at each
  // accepted step.
  struct Coordinate {
    std::vector<double> q, q1, q2, q3;
  };
  std::vector<Coordinate> coordinates;
  double max_energy_error = 0.0;
};

namespace {
namespace odeint = boost::numeric::odeint;

double checked_t_end(double t_end) {
  if (!(t_end > 0.0) || !std::isfinite(t_end)) {
    throw std::invalid_argument(
        fmt::format("nonlinear reference: end time {} must be positive and finite", t_end));
  }
  return t_end;
}

// The planar system on odeint's state (theta, x, thetadot, xdot): its own
// equations, accelerations and jerk of core/model.h.
struct PlanarSystem {
  using Vector = std::array<double, 4>;
  static constexpr std::size_t kDof = 2;
  const Parameters& p;

  static PlanarState to_state(const Vector& y) { return {y[0], y[1], y[2], y[3]}; }
  void derivative(const Vector& y, Vector& dydt, double t) const {
    const PlanarState d = modalbench::derivative(p, to_state(y), t);
    dydt = {d.theta, d.x, d.thetadot, d.xdot};
  }
  // (accelerations, jerks) of each coordinate.
  void higher(const Vector& y, double t, std::array<double, kDof>& acc,
              std::array<double, kDof>& jerk3) const {
    const PlanarState s = to_state(y);
    const Accelerations a = accelerations(p, s, t);
    const Accelerations j = jerk(p, s, t);
    acc = {a.theta, a.x};
    jerk3 = {j.theta, j.x};
  }
  double energy(const Vector& y) const { return modalbench::energy(p, to_state(y)); }
};

// The spherical system on odeint's state (theta, phi, x and their rates).
struct SphericalSystem {
  using Vector = std::array<double, 6>;
  static constexpr std::size_t kDof = 3;
  const Parameters& p;

  static State to_state(const Vector& y) { return {y[0], y[1], y[2], y[3], y[4], y[5]}; }
  void derivative(const Vector& y, Vector& dydt, double t) const {
    const State d = spherical_derivative(p, to_state(y), t);
    for (std::size_t i = 0; i < 6; ++i) dydt[i] = d[i];
  }
  void higher(const Vector& y, double t, std::array<double, kDof>& acc,
              std::array<double, kDof>& jerk3) const {
    const State s = to_state(y);
    const State d = spherical_derivative(p, s, t);
    for (std::size_t i = 0; i < kDof; ++i) acc[i] = d.qdot(i);
    jerk3 = spherical_jerk(p, s, t);
  }
  double energy(const Vector& y) const { return modalbench::energy(p, to_state(y)); }
};

template <class System>
void integrate_system(const System& system, const State& s0, double t_end, ReferenceOptions options,
                      std::vector<double>& times,
                      std::vector<std::array<std::vector<double>, 4>>& nodes,
                      double& max_energy_error) {
  using Vector = typename System::Vector;
  constexpr std::size_t kDof = System::kDof;
  nodes.assign(kDof, {});
  Vector y;
  for (std::size_t i = 0; i < 2 * kDof; ++i) y[i] = s0[i];
  const double e0 = system.energy(y);
  const double e_scale = e0 > 0.0 ? e0 : 1.0;

  auto record = [&](const Vector& z, double t) {
    std::array<double, kDof> acc{}, j{};
    system.higher(z, t, acc, j);
    times.push_back(t);
    for (std::size_t i = 0; i < kDof; ++i) {
      nodes[i][0].push_back(z[i]);
      nodes[i][1].push_back(z[kDof + i]);
      nodes[i][2].push_back(acc[i]);
      nodes[i][3].push_back(j[i]);
    }
    max_energy_error = std::max(max_energy_error, std::abs(system.energy(z) - e0) / e_scale);
  };
  auto rhs = [&system](const Vector& z, Vector& dzdt, double t) { system.derivative(z, dzdt, t); };

  double magnitude = 0.0;
  for (double v : y) magnitude = std::max(magnitude, std::abs(v));
  if (magnitude == 0.0) magnitude = 1.0;  // at rest: nothing moves

    // Runge-Kutta-Fehlberg 7(8) with step-size control: its 8th order keeps
    // the steps long at a tolerance near round-off.
    // GCC 12 sees odeint's stepper copy (its scratch arrays, written before
    // they are read) as a maybe-uninitialized read once inlined here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
  auto stepper = odeint::make_controlled<odeint::runge_kutta_fehlberg78<Vector>>(
      options.tolerance * magnitude, options.tolerance);
#pragma GCC diagnostic pop
  const double dt0 = std::min(1e-4, t_end);
  odeint::integrate_adaptive(stepper, rhs, y, 0.0, t_end, dt0, record);
  if (times.size() < 2 || times.back() != t_end) {
    throw std::runtime_error(
        fmt::format("nonlinear reference: the integrator stopped at t = {} s before {} s",
                    times.empty() ? 0.0 : times.back(), t_end));
  }
}

}  // namespace

NonlinearReference::NonlinearReference(const Parameters& p, const State& s0, double t_end,
                                       ReferenceOptions options)
    : NonlinearReference(p, t_end, integrate(p, s0, checked_t_end(t_end), options)) {}

NonlinearReference::NonlinearReference(const Parameters& p, double t_end, Nodes&& n)
    : p_(p), t_end_(t_end), steps_(n.t.size() - 1), max_energy_error_(n.max_energy_error) {
  coordinates_.reserve(n.coordinates.size());
  for (Nodes::Coordinate& c : n.coordinates) {
    coordinates_.emplace_back(std::vector<double>(n.t), std::move(c.q), std::move(c.q1),
                              std::move(c.q2), std::move(c.q3));
  }
  if (is_damped(p) || is_forced(p)) max_energy_error_ = energy_balance_error(n.t);
}

double NonlinearReference::energy_balance_error(const std::vector<double>& nodes) const {
  // The work of the damping and the forcing, by 8-point Gauss-Legendre on
  // each step of the dense output (its error is far below the reference's).
  const State s0 = state(0.0);
  const double e0 = energy(p_, s0);
  const double scale = e0 > 0.0 ? e0 : 1.0;
  const auto power = [&](double t) {
    const State s = state(t);
    return damping_power(p_, s) + forcing_power(p_, s, t);
  };
  double work = 0.0;
  double worst = 0.0;
  for (std::size_t i = 1; i < nodes.size(); ++i) {
    work += boost::math::quadrature::gauss<double, 8>::integrate(power, nodes[i - 1], nodes[i]);
    worst = std::max(worst, std::abs(energy(p_, state(nodes[i])) - e0 - work) / scale);
  }
  return worst;
}

NonlinearReference::Nodes NonlinearReference::integrate(const Parameters& p, const State& s0,
                                                        double t_end, ReferenceOptions options) {
  if (s0.dof() != coordinate_count(p)) {
    throw std::invalid_argument(
        fmt::format("nonlinear reference: a state of {} coordinates for a system of {}", s0.dof(),
                    coordinate_count(p)));
  }
  Nodes n;
  std::vector<std::array<std::vector<double>, 4>> nodes;
  if (p.joint == Joint::kBall) {
    integrate_system(SphericalSystem{p}, s0, t_end, options, n.t, nodes, n.max_energy_error);
  } else {
    integrate_system(PlanarSystem{p}, s0, t_end, options, n.t, nodes, n.max_energy_error);
  }
  for (auto& c : nodes) {
    n.coordinates.push_back({std::move(c[0]), std::move(c[1]), std::move(c[2]), std::move(c[3])});
  }
  return n;
}

State NonlinearReference::state(double t) const {
  if (!(t >= 0.0 && t <= t_end_)) {
    throw std::out_of_range(
        fmt::format("nonlinear reference: t = {} s is outside [0, {}] s", t, t_end_));
  }
  const std::size_t n = coordinates_.size();
  State s(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.q(i) = coordinates_[i](t);
    s.qdot(i) = coordinates_[i].prime(t);
  }
  return s;
}

}  // namespace modalbench
