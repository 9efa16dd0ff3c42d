#include "bench/frf/frf.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <boost/math/tools/minima.hpp>

#include "bench/run/run.h"
#include "core/error.h"
#include "core/modal.h"
#include "core/parse.h"
#include "core/reference.h"

namespace modalbench::frf {

std::array<DampedMode, 2> damped_modes(const Parameters& p) {
  const DampedModes d = solve_damped_modes(p);
  std::array<DampedMode, 2> out;
  for (int j = 0; j < 2; ++j) {
    const double omega = d.omega(j);
    // An overdamped mode decays at its slower root's rate; an undamped one
    // (zeta exactly 0 from core) not at all.
    const double rate =
        d.overdamped[static_cast<std::size_t>(j)]
            ? std::min(-d.eigenvalues(2 * j).real(), -d.eigenvalues(2 * j + 1).real())
            : -d.eigenvalues(2 * j).real();
    out[static_cast<std::size_t>(j)] = {omega, d.damping_ratio(j), d.damped_omega(j),
                                        is_damped(p) ? rate : 0.0};
  }
  return out;
}

double slowest_decay_time(const Parameters& p) {
  const auto modes = damped_modes(p);
  const double rate = std::min(modes[0].decay_rate, modes[1].decay_rate);
  return rate > 0.0 ? 1.0 / rate : std::numeric_limits<double>::infinity();
}

std::vector<double> default_grid(const Parameters& p) {
  const ModalSolution modes = solve_modes(p);
  const double lo = 0.5 * modes.omega(0);
  const double hi = 1.5 * modes.omega(1);
  if (!(lo >= limits::kMinForcingFrequency && hi <= limits::kMaxForcingFrequency)) {
    throw InputError(fmt::format(
        "the default grid, {} to {} rad/s (half the first natural frequency to 1.5 times the "
        "second), is outside {} to {} rad/s: give --omega",
        lo, hi, limits::kMinForcingFrequency, limits::kMaxForcingFrequency));
  }
  std::vector<double> grid;
  for (int i = 0; i < kLogPoints; ++i) {
    const double u = static_cast<double>(i) / (kLogPoints - 1);
    grid.push_back(lo * std::pow(hi / lo, u));
  }
  grid.front() = lo;
  grid.back() = hi;
  for (const DampedMode& m : damped_modes(p)) {
    const double half_width = 3.0 * 2.0 * m.zeta * m.omega;  // 3 half-power bandwidths
    for (int i = 0; i < kModePoints; ++i) {
      const double u = 2.0 * static_cast<double>(i) / (kModePoints - 1) - 1.0;
      const double w = m.omega + u * half_width;
      if (w > lo && w < hi) grid.push_back(w);
    }
  }
  std::sort(grid.begin(), grid.end());
  // Points closer than 1e-9 relative are one.
  grid.erase(
      std::unique(grid.begin(), grid.end(), [](double l, double r) { return r - l <= 1e-9 * r; }),
      grid.end());
  return grid;
}

std::vector<double> parse_omega_list(const std::string& text) {
  if (text.empty()) throw InputError("--omega '': give a comma-separated list of rad/s");
  std::vector<double> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const std::optional<double> v = parse_number(item);
    if (!v || !std::isfinite(*v) || *v < limits::kMinForcingFrequency ||
        *v > limits::kMaxForcingFrequency) {
      throw InputError(fmt::format(
          "--omega {}: '{}' is not a forcing frequency; give numbers from {} to {} rad/s, "
          "comma-separated, in any order",
          printable(text), printable(item), limits::kMinForcingFrequency,
          limits::kMaxForcingFrequency));
    }
    out.push_back(*v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  std::sort(out.begin(), out.end());
  for (std::size_t i = 1; i < out.size(); ++i) {
    if (out[i] == out[i - 1]) {
      throw InputError(fmt::format("--omega {}: {} is given twice; give each frequency once",
                                   printable(text), out[i]));
    }
  }
  return out;
}

Spans spans(const Parameters& p, double omega) {
  const double tau = slowest_decay_time(p);
  const double period = 2.0 * std::numbers::pi / omega;
  Spans s;
  s.settle = std::max(kSettleDecayTimes * tau, kSettlePeriods * period);
  const double fit = std::max(kFitDecayTimes * tau, kFitPeriods * period);
  s.fit_periods = static_cast<int>(std::min(std::ceil(fit / period - 1e-9), 1e9));
  s.fit = s.fit_periods * period;
  return s;
}

namespace {

double principal_phase(double phase) {
  return phase <= -std::numbers::pi ? std::numbers::pi : phase + 0.0;
}

struct StepCounts {
  std::int64_t settle = 0;
  std::int64_t fit = 0;
};

StepCounts step_counts(const Parameters& p, double omega, double dt) {
  const Spans s = spans(p, omega);
  const double settle = std::ceil(s.settle / dt);
  const double fit = std::round(s.fit / dt);
  const double most = static_cast<double>(limits::kMaxSteps);
  if (!(settle + fit <= most)) return {limits::kMaxSteps, limits::kMaxSteps};
  return {static_cast<std::int64_t>(settle), static_cast<std::int64_t>(fit)};
}

}  // namespace

std::int64_t point_steps(const Parameters& p, double omega, double dt) {
  const StepCounts c = step_counts(p, omega, dt);
  return c.settle + c.fit;
}

HarmonicFit fit_harmonic(std::span<const double> t, std::span<const double> y, double omega) {
  if (t.size() != y.size() || t.size() < 3) {
    throw std::invalid_argument("fit_harmonic: needs at least 3 samples, as many t as y");
  }
  const auto n = static_cast<Eigen::Index>(t.size());
  Eigen::MatrixX3d a(n, 3);
  Eigen::VectorXd b(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double w = omega * t[static_cast<std::size_t>(k)];
    a(k, 0) = 1.0;
    a(k, 1) = std::sin(w);
    a(k, 2) = std::cos(w);
    b(k) = y[static_cast<std::size_t>(k)];
  }
  const Eigen::Vector3d c = a.colPivHouseholderQr().solve(b);
  HarmonicFit f;
  f.offset = c(0);
  f.amplitude = std::hypot(c(1), c(2));
  f.phase = f.amplitude == 0.0 ? 0.0 : principal_phase(std::atan2(c(2), c(1)));
  return f;
}

const char* status_name(Status s) {
  switch (s) {
    case Status::kOk:
      return "ok";
    case Status::kDiverged:
      return "diverged";
    case Status::kCrashed:
      return "crashed";
    case Status::kTimedOut:
      return "timed_out";
    case Status::kFailed:
      return "failed";
  }
  return "failed";
}

Scenario at_omega(const Scenario& s, double omega) {
  Scenario out = s;
  out.parameters.Omega = omega;
  return out;
}

PlanarState steady_initial_state(const Parameters& p, double omega) {
  const SteadyState ss = steady_state(p, omega);
  return {ss.theta.amplitude * std::sin(ss.theta.phase), ss.x.amplitude * std::sin(ss.x.phase),
          omega * ss.theta.amplitude * std::cos(ss.theta.phase),
          omega * ss.x.amplitude * std::cos(ss.x.phase)};
}

Point run_point(const EngineVariant& ev, const Scenario& s, double omega, double dt) {
  const Scenario sc = at_omega(s, omega);
  const Parameters& p = sc.parameters;
  const StepCounts counts = step_counts(p, omega, dt);
  if (counts.settle + counts.fit >= limits::kMaxSteps) {
    throw InputError(
        fmt::format("--dt {}: a point at Omega = {} rad/s would take more than {} steps", dt, omega,
                    limits::kMaxSteps));
  }
  BuildResult built;
  capture_output([&] { built = ev.engine->build(sc, *ev.variant, dt, {}); });
  if (!built.simulation) {
    throw RefusedError(
        fmt::format("{} refuses scenario {}: {}", ev.full_name(), sc.name, built.refusal));
  }
  Simulation& sim = *built.simulation;
  const PlanarState s0 = steady_initial_state(p, omega);
  sim.set_state(s0);

  Point out;
  out.omega = omega;
  const std::int64_t total = counts.settle + counts.fit;
  const auto fit_n = static_cast<std::size_t>(counts.fit);
  std::vector<double> t, theta, x;
  t.reserve(fit_n);
  theta.reserve(fit_n);
  x.reserve(fit_n);
  for (std::int64_t i = 1; i <= total; ++i) {
    sim.step();
    const PlanarState q = sim.state();
    out.steps = i;
    if (divergent(q)) {
      out.status = Status::kDiverged;
      out.message = fmt::format("diverged at t = {} s", sim.time());
      return out;
    }
    if (i > counts.settle) {
      t.push_back(sim.time());
      theta.push_back(q.theta);
      x.push_back(q.x);
    }
  }
  out.engine = {fit_harmonic(t, theta, omega), fit_harmonic(t, x, omega)};

  // The reference from the same state, at the engine's own times (covering
  // a clock that drifts from k dt by round-off).
  const double t_end = std::max(t.back(), static_cast<double>(total) * dt) + dt;
  const NonlinearReference reference(p, s0, t_end);
  std::vector<double> ref_theta(fit_n), ref_x(fit_n);
  for (std::size_t k = 0; k < fit_n; ++k) {
    const PlanarState q = reference.state(t[k]);
    ref_theta[k] = q.theta;
    ref_x[k] = q.x;
  }
  out.reference = {fit_harmonic(t, ref_theta, omega), fit_harmonic(t, ref_x, omega)};
  return out;
}

double forcing_scale(const Parameters& p) { return p.F0 != 0.0 ? p.F0 : p.T0; }

std::array<Peak, 2> exact_peaks(const Parameters& p) {
  const auto modes = damped_modes(p);
  const double scale = std::abs(forcing_scale(p));
  const double middle = std::sqrt(modes[0].omega * modes[1].omega);
  std::array<Peak, 2> out;
  for (int j = 0; j < 2; ++j) {
    const DampedMode& m = modes[static_cast<std::size_t>(j)];
    double lo = m.omega * std::max(1e-3, 1.0 - 6.0 * m.zeta);
    double hi = m.omega * (1.0 + 6.0 * m.zeta);
    if (j == 0) hi = std::min(hi, middle);
    if (j == 1) lo = std::max(lo, middle);
    const auto minus_amplitude = [&](double w) {
      return -steady_state(p, w).theta.amplitude / scale;
    };
    const auto [w, f] = boost::math::tools::brent_find_minima(
        minus_amplitude, lo, hi, std::numeric_limits<double>::digits / 2);
    const double margin = 1e-6 * (hi - lo);
    out[static_cast<std::size_t>(j)] = {w - lo > margin && hi - w > margin, w, -f};
  }
  return out;
}

std::array<Peak, 2> sampled_peaks(const Parameters& p, std::span<const double> omega,
                                  std::span<const double> amplitude) {
  if (omega.size() != amplitude.size()) {
    throw std::invalid_argument("sampled_peaks: as many amplitudes as frequencies");
  }
  const auto modes = damped_modes(p);
  const double scale = std::abs(forcing_scale(p));
  std::array<Peak, 2> out;
  for (std::size_t j = 0; j < 2; ++j) {
    const double mine = std::log(modes[j].omega);
    const double other = std::log(modes[1 - j].omega);
    std::size_t best = omega.size();
    for (std::size_t i = 0; i < omega.size(); ++i) {
      const double lw = std::log(omega[i]);
      if (!(std::abs(lw - mine) < std::abs(lw - other)) || !std::isfinite(amplitude[i])) continue;
      if (best == omega.size() || amplitude[i] > amplitude[best]) best = i;
    }
    if (best == omega.size() || best == 0 || best + 1 == omega.size()) continue;
    const double a0 = amplitude[best - 1], a1 = amplitude[best], a2 = amplitude[best + 1];
    if (!std::isfinite(a0) || !std::isfinite(a2) || !(a0 > 0.0) || !(a2 > 0.0) || a1 < a0 ||
        a1 < a2) {
      continue;
    }
    // The parabola y = y1 + beta u + alpha u^2 through (u, log a), u = omega - omega_best.
    const double u0 = omega[best - 1] - omega[best], u2 = omega[best + 1] - omega[best];
    const double y0 = std::log(a0 / scale), y1 = std::log(a1 / scale), y2 = std::log(a2 / scale);
    const double alpha = ((y2 - y1) / u2 - (y0 - y1) / u0) / (u2 - u0);
    const double beta = (y2 - y1) / u2 - alpha * u2;
    if (!(alpha < 0.0)) continue;
    const double u = -beta / (2.0 * alpha);
    out[j] = {true, omega[best] + u, std::exp(y1 - beta * beta / (4.0 * alpha))};
  }
  return out;
}

}  // namespace modalbench::frf
