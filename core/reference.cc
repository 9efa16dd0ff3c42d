#include "core/reference.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <boost/math/quadrature/gauss.hpp>
#include <boost/numeric/odeint.hpp>

namespace modalbench {

namespace {
namespace odeint = boost::numeric::odeint;
using Vector4 = std::array<double, 4>;

PlanarState to_state(const Vector4& y) { return {y[0], y[1], y[2], y[3]}; }
}  // namespace

struct NonlinearReference::Nodes {
  // theta, x with their first three time derivatives at each accepted step.
  std::vector<double> t, th, th1, th2, th3, x, x1, x2, x3;
  double max_energy_error = 0.0;
};

namespace {

double checked_t_end(double t_end) {
  if (!(t_end > 0.0) || !std::isfinite(t_end)) {
    throw std::invalid_argument(
        fmt::format("nonlinear reference: end time {} must be positive and finite", t_end));
  }
  return t_end;
}

}  // namespace

NonlinearReference::NonlinearReference(const Parameters& p, const PlanarState& s0, double t_end,
                                       ReferenceOptions options)
    : NonlinearReference(p, t_end, integrate(p, s0, checked_t_end(t_end), options)) {}

NonlinearReference::NonlinearReference(const Parameters& p, double t_end, Nodes&& n)
    : p_(p),
      t_end_(t_end),
      steps_(n.t.size() - 1),
      max_energy_error_(n.max_energy_error),
      theta_(std::vector<double>(n.t), std::move(n.th), std::move(n.th1), std::move(n.th2),
             std::move(n.th3)),
      x_(std::vector<double>(n.t), std::move(n.x), std::move(n.x1), std::move(n.x2),
         std::move(n.x3)) {
  if (is_damped(p) || is_forced(p)) max_energy_error_ = energy_balance_error(n.t);
}

double NonlinearReference::energy_balance_error(const std::vector<double>& nodes) const {
  // The work of the damping and the forcing, by 8-point Gauss-Legendre on
  // each step of the dense output (its error is far below the reference's).
  const PlanarState s0 = state(0.0);
  const double e0 = energy(p_, s0);
  const double scale = e0 > 0.0 ? e0 : 1.0;
  const auto power = [&](double t) {
    const PlanarState s = state(t);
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

NonlinearReference::Nodes NonlinearReference::integrate(const Parameters& p, const PlanarState& s0,
                                                        double t_end, ReferenceOptions options) {
  NonlinearReference::Nodes n;
  const double e0 = energy(p, s0);
  const double e_scale = e0 > 0.0 ? e0 : 1.0;

  auto record = [&](const Vector4& y, double t) {
    const PlanarState s = to_state(y);
    const Accelerations acc = accelerations(p, s, t);
    const Accelerations j = jerk(p, s, t);
    n.t.push_back(t);
    n.th.push_back(s.theta);
    n.th1.push_back(s.thetadot);
    n.th2.push_back(acc.theta);
    n.th3.push_back(j.theta);
    n.x.push_back(s.x);
    n.x1.push_back(s.xdot);
    n.x2.push_back(acc.x);
    n.x3.push_back(j.x);
    n.max_energy_error = std::max(n.max_energy_error, std::abs(energy(p, s) - e0) / e_scale);
  };
  auto system = [&p](const Vector4& y, Vector4& dydt, double t) {
    const PlanarState d = derivative(p, to_state(y), t);
    dydt = {d.theta, d.x, d.thetadot, d.xdot};
  };

  Vector4 y = {s0.theta, s0.x, s0.thetadot, s0.xdot};
  double magnitude = 0.0;
  for (double v : y) magnitude = std::max(magnitude, std::abs(v));
  if (magnitude == 0.0) magnitude = 1.0;  // at rest: nothing moves

    // Runge-Kutta-Fehlberg 7(8) with step-size control: its 8th order keeps
    // the steps long at a tolerance near round-off.
    // GCC 12 sees odeint's stepper copy (its scratch arrays, written before
    // they are read) as a maybe-uninitialized read once inlined here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
  auto stepper = odeint::make_controlled<odeint::runge_kutta_fehlberg78<Vector4>>(
      options.tolerance * magnitude, options.tolerance);
#pragma GCC diagnostic pop
  const double dt0 = std::min(1e-4, t_end);
  odeint::integrate_adaptive(stepper, system, y, 0.0, t_end, dt0, record);
  if (n.t.size() < 2 || n.t.back() != t_end) {
    throw std::runtime_error(
        fmt::format("nonlinear reference: the integrator stopped at t = {} s before {} s",
                    n.t.empty() ? 0.0 : n.t.back(), t_end));
  }
  return n;
}

PlanarState NonlinearReference::state(double t) const {
  if (!(t >= 0.0 && t <= t_end_)) {
    throw std::out_of_range(
        fmt::format("nonlinear reference: t = {} s is outside [0, {}] s", t, t_end_));
  }
  return {theta_(t), x_(t), theta_.prime(t), x_.prime(t)};
}

}  // namespace modalbench
