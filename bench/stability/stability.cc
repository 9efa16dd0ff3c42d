#include "bench/stability/stability.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Dense>

#include "bench/run/run.h"
#include "core/modal.h"

namespace modalbench::stability {

namespace {

// A growth above the limit by at most this many times the limit is one a
// run too short may leave undecided (finish()).
constexpr double kUndecidedBand = 10.0;

class CoreStepper final : public Stepper {
 public:
  CoreStepper(CoreStep scheme, const Scenario& s, double dt)
      : step_(scheme), p_(s.parameters), s_(s.initial_state()), dt_(dt) {}
  PlanarState step() override {
    s_ = step_(p_, s_, dt_, static_cast<double>(k_) * dt_);
    ++k_;
    return s_;
  }

 private:
  CoreStep step_;
  Parameters p_;
  PlanarState s_;
  double dt_;
  std::int64_t k_ = 0;
};

// The one-step map fitted as the trajectory streams by: the normal
// equations G = sum w^2 z_k z_k^T, B = sum w^2 z_{k+1} z_k^T of the least
// squares A = B G^-1, with z the state in energy-norm units (and, when
// forced, sin and cos of Omega t at the steady state's size) and w = 1/|z_k|.
class MapFit {
 public:
  MapFit(const Parameters& p, double dt) : p_(p), dt_(dt), forced_(is_forced(p)) {
    const ModalSolution m = solve_modes(p);
    scale_ << std::sqrt(m.stiffness(0, 0)), std::sqrt(m.stiffness(1, 1)), std::sqrt(m.mass(0, 0)),
        std::sqrt(m.mass(1, 1));
    const int n = forced_ ? 6 : 4;
    g_ = Eigen::MatrixXd::Zero(n, n);
    b_ = Eigen::MatrixXd::Zero(n, n);
    if (forced_) {
      // The steady state's size in the same units, so that the forcing's
      // two coordinates weigh like the response they drive.
      const SteadyState ss = steady_state(p, p.Omega);
      const double th = ss.theta.amplitude, x = ss.x.amplitude;
      forcing_scale_ = energy_norm({th, x, p.Omega * th, p.Omega * x});
      if (!(forcing_scale_ > 0.0)) forcing_scale_ = 1.0;
    }
  }

  void add(std::int64_t k, const PlanarState& from, const PlanarState& to) {
    const Eigen::VectorXd a = vec(k, from);
    const Eigen::VectorXd b = vec(k + 1, to);
    const double n2 = a.squaredNorm();
    if (!(n2 > 0.0)) return;
    g_.noalias() += a * a.transpose() / n2;
    b_.noalias() += b * a.transpose() / n2;
  }

  // The spectral radius of the fitted map, on the subspace the data spans,
  // and its standard error from `states` (the trajectory fitted): the least
  // squares' variance of the map, sigma^2 G^-1 (sigma^2 the weighted
  // residuals' per coordinate), carried to the largest eigenvalue by its
  // first-order perturbation u^T dA v / u^T v (u, v its left and right
  // eigenvectors). A run that spans the direction of the growing mode
  // poorly (a short one) has a large error there.
  std::pair<double, double> spectral_radius(const std::vector<PlanarState>& states) const {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eg(g_);
    const Eigen::VectorXd& lam = eg.eigenvalues();
    const double top = lam.maxCoeff();
    if (!(top > 0.0)) return {0.0, 0.0};
    std::vector<Eigen::Index> keep;
    for (Eigen::Index i = 0; i < lam.size(); ++i) {
      if (lam(i) > 1e-12 * top) keep.push_back(i);
    }
    const auto r = static_cast<Eigen::Index>(keep.size());
    Eigen::MatrixXd q(g_.rows(), r);
    Eigen::VectorXd inv(r);
    for (Eigen::Index j = 0; j < r; ++j) {
      q.col(j) = eg.eigenvectors().col(keep[static_cast<std::size_t>(j)]);
      inv(j) = 1.0 / lam(keep[static_cast<std::size_t>(j)]);
    }
    const Eigen::MatrixXd reduced = q.transpose() * b_ * q * inv.asDiagonal();
    Eigen::EigenSolver<Eigen::MatrixXd> es(reduced, true);
    Eigen::Index top_i = 0;
    for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
      if (std::abs(es.eigenvalues()(i)) > std::abs(es.eigenvalues()(top_i))) top_i = i;
    }
    const std::complex<double> top_lambda = es.eigenvalues()(top_i);
    const double rho = std::abs(top_lambda);
    // The left eigenvector: the eigenvector of the transpose of the same value.
    Eigen::EigenSolver<Eigen::MatrixXd> left(reduced.transpose(), true);
    Eigen::Index left_i = 0;
    for (Eigen::Index i = 0; i < left.eigenvalues().size(); ++i) {
      if (std::abs(left.eigenvalues()(i) - top_lambda) <
          std::abs(left.eigenvalues()(left_i) - top_lambda)) {
        left_i = i;
      }
    }
    const Eigen::VectorXcd v = es.eigenvectors().col(top_i);
    const Eigen::VectorXcd u = left.eigenvectors().col(left_i);
    const Eigen::MatrixXd map = b_ * q * inv.asDiagonal() * q.transpose();
    double residual = 0.0;
    for (std::size_t k = 0; k + 1 < states.size(); ++k) {
      const auto kk = static_cast<std::int64_t>(k);
      const Eigen::VectorXd a = vec(kk, states[k]);
      const double n2 = a.squaredNorm();
      if (n2 > 0.0) residual += (vec(kk + 1, states[k + 1]) - map * a).squaredNorm() / n2;
    }
    const double pairs = static_cast<double>(states.size()) - 1.0;
    const double dof = std::max(1.0, pairs - static_cast<double>(r));
    const double sigma2 = residual / (static_cast<double>(g_.rows()) * dof);
    double spread = 0.0;  // v^H G^-1 v in the reduced coordinates, where G is diagonal
    for (Eigen::Index j = 0; j < r; ++j) spread += std::norm(v(j)) * inv(j);
    const double overlap = std::abs(u.cwiseProduct(v).sum());
    const double error = overlap > 0.0 ? std::sqrt(sigma2 * u.squaredNorm() * spread) / overlap
                                       : std::numeric_limits<double>::infinity();
    return {rho, error};
  }

  double energy_norm(const PlanarState& s) const {
    const double a = scale_(0) * s.theta, b = scale_(1) * s.x, c = scale_(2) * s.thetadot,
                 d = scale_(3) * s.xdot;
    return std::sqrt(a * a + b * b + c * c + d * d);
  }

 private:
  Eigen::VectorXd vec(std::int64_t k, const PlanarState& s) const {
    Eigen::VectorXd v(forced_ ? 6 : 4);
    v(0) = scale_(0) * s.theta;
    v(1) = scale_(1) * s.x;
    v(2) = scale_(2) * s.thetadot;
    v(3) = scale_(3) * s.xdot;
    if (forced_) {
      const double t = static_cast<double>(k) * dt_;
      v(4) = forcing_scale_ * std::sin(p_.Omega * t);
      v(5) = forcing_scale_ * std::cos(p_.Omega * t);
    }
    return v;
  }

  Parameters p_;
  double dt_;
  bool forced_;
  Eigen::Vector4d scale_;
  double forcing_scale_ = 1.0;
  Eigen::MatrixXd g_, b_;
};

Growth finish(const MapFit& fit, const std::vector<PlanarState>& states, std::int64_t steps) {
  std::vector<double> energy;
  energy.reserve(states.size());
  for (const PlanarState& s : states) energy.push_back(fit.energy_norm(s));
  Growth g;
  double resolution = 0.0;
  std::tie(g.spectral_radius, resolution) = fit.spectral_radius(states);
  g.run_growth = std::pow(g.spectral_radius, static_cast<double>(steps));
  g.resolution = static_cast<double>(steps) * resolution;
  const std::size_t n = energy.size();
  const std::size_t quarter = std::max<std::size_t>(1, n / 4);
  if (n >= 2) {
    const double first =
        *std::max_element(energy.begin(), energy.begin() + static_cast<long>(quarter));
    const double last = *std::max_element(energy.end() - static_cast<long>(quarter), energy.end());
    g.envelope_ratio = first > 0.0 ? last / first : std::numeric_limits<double>::infinity();
  }
  g.growing = !(g.run_growth <= kGrowthLimit);
  // Growth just above the limit from a fit that cannot resolve growth of
  // the limit's size (a run too short to span the growing mode) is no
  // verdict. Growth of many times the limit is one whatever the estimate
  // says: at the onset of an instability the map is far from constant over
  // the run and the residuals overstate the error.
  g.undecided = g.growing && std::isfinite(g.run_growth) && !(g.resolution <= kGrowthLimit - 1.0) &&
                g.run_growth - g.resolution <= kGrowthLimit &&
                g.run_growth - 1.0 <= kUndecidedBand * (kGrowthLimit - 1.0);
  return g;
}

// Why a trial is no verdict: its growth and the fit's resolution, per step
// and over the run.
std::string undecided_message(const Growth& g, std::int64_t steps, double duration) {
  const auto n = static_cast<double>(steps);
  return fmt::format(
      "undecided: run too short to resolve growth of {:.3g} per step ({:.3g} over {} steps): the "
      "fit's resolution is {:.3g} per step ({:.3g} over the run), above the growth limit {:.3g}; "
      "search over a longer duration than {} s",
      g.spectral_radius - 1.0, g.run_growth - 1.0, steps, g.resolution / n, g.resolution,
      kGrowthLimit - 1.0, duration);
}

}  // namespace

StepperFactory core_stepper(CoreStep step) {
  return [step](const Scenario& s, double dt) -> std::unique_ptr<Stepper> {
    return std::make_unique<CoreStepper>(step, s, dt);
  };
}

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::kStable:
      return "stable";
    case Outcome::kGrowing:
      return "growing";
    case Outcome::kDiverged:
      return "diverged";
    case Outcome::kCrashed:
      return "crashed";
    case Outcome::kFailed:
      return "failed";
    case Outcome::kUndecided:
      return "undecided";
  }
  return "failed";
}

const char* status_name(SearchStatus s) {
  switch (s) {
    case SearchStatus::kFound:
      return "found";
    case SearchStatus::kStableAtCap:
      return "stable_at_cap";
    case SearchStatus::kUnstableEverywhere:
      return "unstable_everywhere";
    case SearchStatus::kFailed:
      return "failed";
    case SearchStatus::kUndecided:
      return "undecided";
  }
  return "found";
}

Growth measure_growth(const Parameters& p, const std::vector<PlanarState>& states, double dt) {
  MapFit fit(p, dt);
  for (std::size_t k = 0; k + 1 < states.size(); ++k) {
    fit.add(static_cast<std::int64_t>(k), states[k], states[k + 1]);
  }
  return finish(fit, states, static_cast<std::int64_t>(states.size()) - 1);
}

Scenario scaled(const Scenario& s, double scale) {
  Scenario out = s;
  out.initial.theta0_deg *= scale;
  out.initial.x0 *= scale;
  out.initial.thetadot0 *= scale;
  out.initial.xdot0 *= scale;
  out.parameters.F0 *= scale;
  out.parameters.T0 *= scale;
  return out;
}

Trial run_trial(const Scenario& scenario, const StepperFactory& factory, double dt,
                std::int64_t max_steps) {
  Trial t;
  t.dt = dt;
  const std::int64_t n = scenario.steps(dt);
  if (n > max_steps || n < 1) {
    throw InputError(fmt::format("stability: dt {} gives {} steps over {} s, outside 1..{}", dt, n,
                                 scenario.duration, max_steps));
  }
  std::unique_ptr<Stepper> stepper = factory(scenario, dt);
  MapFit fit(scenario.parameters, dt);
  std::vector<PlanarState> states;
  states.reserve(static_cast<std::size_t>(n) + 1);
  states.push_back(scenario.initial_state());
  for (std::int64_t k = 0; k < n; ++k) {
    const PlanarState next = stepper->step();
    ++t.steps;
    if (divergent(next)) {
      t.outcome = Outcome::kDiverged;
      t.message =
          fmt::format("diverged at t = {:.6g} s (step {})", static_cast<double>(k + 1) * dt, k + 1);
      t.growth = finish(fit, states, t.steps - 1);
      return t;
    }
    fit.add(k, states.back(), next);
    states.push_back(next);
  }
  t.growth = finish(fit, states, t.steps);
  if (t.growth.undecided) {
    t.outcome = Outcome::kUndecided;
    t.message = undecided_message(t.growth, t.steps, scenario.duration);
    return t;
  }
  t.outcome = t.growth.growing ? Outcome::kGrowing : Outcome::kStable;
  return t;
}

SearchResult search(const Scenario& scenario, const TrialFunction& trial,
                    const SearchSettings& settings) {
  SearchResult r;
  const double hi_cap = scenario.duration / static_cast<double>(settings.min_steps);
  const double lo_cap = scenario.duration / static_cast<double>(settings.max_steps);
  // A failed or undecided trial says nothing of stability: the search
  // stops there.
  struct Stop {
    SearchStatus status;
  };
  auto run_at = [&](double dt) {
    r.trials.push_back(trial(dt));
    if (r.trials.back().outcome == Outcome::kFailed) throw Stop{SearchStatus::kFailed};
    if (r.trials.back().outcome == Outcome::kUndecided) throw Stop{SearchStatus::kUndecided};
    return is_stable(r.trials.back().outcome);
  };
  try {
    double dt = std::clamp(scenario.dt, lo_cap, hi_cap);
    std::optional<double> lo, hi;  // stable, unstable
    if (run_at(dt)) {
      lo = dt;
      for (int i = 0; i < settings.max_bracket_tries && !hi; ++i) {
        if (*lo >= hi_cap) break;
        dt = std::min(*lo * settings.factor, hi_cap);
        if (run_at(dt)) {
          lo = dt;
        } else {
          hi = dt;
        }
      }
      if (!hi) {
        r.status = SearchStatus::kStableAtCap;
        r.dt_max = lo;
        return r;
      }
    } else {
      hi = dt;
      for (int i = 0; i < settings.max_bracket_tries && !lo; ++i) {
        if (*hi <= lo_cap) break;
        dt = std::max(*hi / settings.factor, lo_cap);
        if (run_at(dt)) {
          lo = dt;
        } else {
          hi = dt;
        }
      }
      if (!lo) {
        r.status = SearchStatus::kUnstableEverywhere;
        r.dt_unstable = hi;
        return r;
      }
    }
    while (*hi / *lo > 1.0 + settings.tolerance) {
      const double mid = std::sqrt(*lo * *hi);
      if (run_at(mid)) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    r.status = SearchStatus::kFound;
    r.dt_max = lo;
    r.dt_unstable = hi;
    return r;
  } catch (const Stop& stop) {
    r.status = stop.status;
    r.dt_max.reset();
    r.dt_unstable.reset();
    return r;
  }
}

double semi_implicit_euler_boundary(double zeta, DampingScheme damping) {
  const double root = 2.0 * std::sqrt(zeta * zeta + 1.0);
  return damping == DampingScheme::kImplicit ? root + 2.0 * zeta : root - 2.0 * zeta;
}

double runge_kutta_boundary(int order, std::complex<double> lambda) {
  if (order < 1 || order > 4) throw std::invalid_argument("runge_kutta_boundary: order 1..4");
  auto excess = [&](double h) {
    const std::complex<double> z = lambda * h;
    std::complex<double> term = 1.0, sum = 1.0;
    for (int k = 1; k <= order; ++k) {
      term *= z / static_cast<double>(k);
      sum += term;
    }
    return std::norm(sum) - 1.0;
  };
  const double scale = std::abs(lambda);
  if (!(scale > 0.0)) return std::numeric_limits<double>::infinity();
  // Just after h = 0, |R|^2 - 1 = 2 Re(lambda) h + O(h^2): a growing
  // eigenvalue is unstable at every step, a decaying one stable at small
  // ones. On the imaginary axis (undamped) the next terms decide: |z|^2 for
  // order 1, |z|^4 / 4 for order 2 (unstable at every step), -|z|^4 / 12
  // and -|z|^6 / 72 for orders 3 and 4 (stable at small steps).
  const double re = lambda.real() / scale;
  if (re > 1e-12) return 0.0;
  if (re >= -1e-12 && order <= 2) return 0.0;
  // Scan up from |lambda| h = 1e-2 (where the sign is above round-off) to
  // the first crossing, and bisect it; a crossing below the start is
  // bisected between 0 and there.
  double prev = 1e-2 / scale;
  auto bisect = [&](double a, double b) {
    for (int i = 0; i < 200; ++i) {
      const double m = 0.5 * (a + b);
      (excess(m) > 0.0 ? b : a) = m;
    }
    return a;
  };
  if (excess(prev) > 0.0) return bisect(0.0, prev);
  for (double h = prev * 1.001; h < 10.0 / scale; h *= 1.001) {
    if (excess(h) > 0.0) return bisect(prev, h);
    prev = h;
  }
  return std::numeric_limits<double>::infinity();
}

Theory theory(const Variant& variant, const Parameters& p) {
  const DampedModes m = solve_damped_modes(p);
  const double omega2 = m.omega(1);
  Theory t;
  // The positions-first step with explicit damping has the velocities-first
  // one's determinant and trace (docs/model.md, section 9), so its boundary.
  if (variant.scheme == Scheme::kSemiImplicitEuler ||
      variant.scheme == Scheme::kSemiImplicitEulerPositionsFirst) {
    // Per mode, the one-mode formula; the step is limited by the mode that
    // gives the smallest h.
    double h = std::numeric_limits<double>::infinity();
    for (int j = 0; j < 2; ++j) {
      const double zeta = std::isfinite(m.damping_ratio(j)) ? m.damping_ratio(j) : 0.0;
      if (m.omega(j) > 0.0)
        h = std::min(h, semi_implicit_euler_boundary(zeta, variant.damping) / m.omega(j));
    }
    t.omega_dt = omega2 * h;
    t.formula = is_damped(p)
                    ? (variant.damping == DampingScheme::kImplicit
                           ? "semi-implicit Euler, damping implicit: 2 zeta + 2 sqrt(zeta^2 + 1)"
                           : "semi-implicit Euler, damping explicit: 2 sqrt(zeta^2 + 1) - 2 zeta")
                    : "semi-implicit Euler: 2";
    return t;
  }
  if (variant.scheme == Scheme::kExplicitRungeKutta) {
    double h = std::numeric_limits<double>::infinity();
    for (Eigen::Index k = 0; k < 4; ++k)
      h = std::min(h, runge_kutta_boundary(variant.order, m.eigenvalues(k)));
    t.omega_dt = omega2 * h;
    t.formula = fmt::format(
        "explicit Runge-Kutta of order {} (stability function the degree-{} Taylor polynomial of "
        "e^z)",
        variant.order, variant.order);
    return t;
  }
  t.formula = "none known";
  return t;
}

}  // namespace modalbench::stability
