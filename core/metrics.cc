#include "core/metrics.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <boost/math/tools/minima.hpp>

#include "core/spherical.h"

namespace modalbench {

std::vector<std::string> value_names(const Parameters& p) {
  std::vector<std::string> out;
  for (std::string_view c : coordinate_names(p)) out.emplace_back(c);
  for (std::string_view c : coordinate_names(p)) out.push_back(std::string(c) + "dot");
  return out;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Samples of the N modal coordinates, decimated.
template <int N>
struct ModalSamples {
  std::vector<double> t;
  std::vector<double> eta[static_cast<std::size_t>(N)];
};

template <int N>
ModalSamples<N> modal_samples(const ModalSolution& modes, const Trajectory& tr,
                              std::size_t max_samples) {
  using VecN = Eigen::Matrix<double, N, 1>;
  const std::size_t n = tr.t.size();
  const std::size_t stride = std::max<std::size_t>(1, (n + max_samples - 1) / max_samples);
  const Eigen::Matrix<double, N, N> shapes = modes.shapes;
  const Eigen::Matrix<double, N, N> inverse = shapes.inverse();
  ModalSamples<N> out;
  for (std::size_t k = 0; k < n; k += stride) {
    VecN q;
    for (int i = 0; i < N; ++i) q(i) = tr.q[k].q(static_cast<std::size_t>(i));
    const VecN eta = inverse * q;
    out.t.push_back(tr.t[k]);
    for (int i = 0; i < N; ++i) out.eta[i].push_back(eta(i));
  }
  return out;
}

/// cos(w t_k) and sin(w t_k) at every sample: the basis of a mode whose
/// frequency a search holds while it moves the other's, computed once
/// instead of in each fit.
struct FixedMode {
  int mode = -1;  ///< which mode, or -1 for none
  std::vector<double> c, s;
};

FixedMode fixed_mode(const std::vector<double>& t, int mode, double w) {
  FixedMode f;
  if (!(w > 0.0)) return f;
  f.mode = mode;
  f.c.reserve(t.size());
  f.s.reserve(t.size());
  for (double tk : t) {
    f.c.push_back(std::cos(w * tk));
    f.s.push_back(std::sin(w * tk));
  }
  return f;
}

/// The held modes' bases by mode (null: computed), for N modes.
template <int N>
using HeldModes = std::array<const FixedMode*, static_cast<std::size_t>(N)>;

/// Least-squares fit of y by c0 + sum_j a_j cos(w_j t) + b_j sin(w_j t) for
/// the frequencies w (those > 0), on every `stride`-th sample, the basis of
/// each mode `held` holds taken from it. Returns the residual sum of squares
/// and, through `amplitudes`, hypot(a_j, b_j).
template <int N>
double sinusoid_fit(const std::vector<double>& t, const std::vector<double>& y,
                    const Eigen::Matrix<double, N, 1>& w,
                    Eigen::Matrix<double, N, 1>* amplitudes = nullptr, std::size_t stride = 1,
                    const HeldModes<N>& held = {}) {
  // 1 + 2 N columns at most; for more than two modes a row to spare, which
  // keeps GCC 12 from a false array-bounds warning on the 7-vector's packet
  // loads (two modes keep the planar fit's 5 x 5 arithmetic).
  constexpr int kMax = N == 2 ? 5 : 2 * N + 2;
  int columns = 1;
  int column_of[static_cast<std::size_t>(N)];
  for (int j = 0; j < N; ++j) column_of[j] = -1;
  for (int j = 0; j < N; ++j) {
    if (w(j) > 0.0) {
      column_of[j] = columns;
      columns += 2;
    }
  }
  Eigen::Matrix<double, kMax, kMax> ata = Eigen::Matrix<double, kMax, kMax>::Zero();
  Eigen::Matrix<double, kMax, 1> aty = Eigen::Matrix<double, kMax, 1>::Zero();
  double yty = 0.0;
  Eigen::Matrix<double, kMax, 1> basis = Eigen::Matrix<double, kMax, 1>::Zero();
  for (std::size_t k = 0; k < t.size(); k += stride) {
    basis(0) = 1.0;
    for (int j = 0; j < N; ++j) {
      if (column_of[j] < 0) continue;
      const FixedMode* fixed = held[static_cast<std::size_t>(j)];
      if (fixed != nullptr && fixed->mode == j) {
        basis(column_of[j]) = fixed->c[k];
        basis(column_of[j] + 1) = fixed->s[k];
        continue;
      }
      basis(column_of[j]) = std::cos(w(j) * t[k]);
      basis(column_of[j] + 1) = std::sin(w(j) * t[k]);
    }
    ata.noalias() += basis * basis.transpose();
    aty += basis * y[k];
    yty += y[k] * y[k];
  }
  const Eigen::VectorXd c = ata.topLeftCorner(columns, columns).ldlt().solve(aty.head(columns));
  if (amplitudes != nullptr) {
    for (int j = 0; j < N; ++j) {
      (*amplitudes)(j) = column_of[j] < 0 ? 0.0 : std::hypot(c(column_of[j]), c(column_of[j] + 1));
    }
  }
  return std::max(0.0, yty - c.dot(aty.head(columns)));
}

struct DampedFit {
  double omega = 0.0;
  double sigma = 0.0;
  double amplitude = 0.0;  ///< at t_mid
  bool converged = false;
};

/// Fits y(t) = c + sum_j e^(sigma_j tau) (a_j cos w_j tau + b_j sin w_j tau),
/// tau = t - t_mid, by Gauss-Newton: mode i's c, a, b, sigma and w are free;
/// the other modes' a and b are free with their sigma and w held.
template <int N>
DampedFit damped_sinusoid_fit(const std::vector<double>& t, const std::vector<double>& y, int i,
                              const Eigen::Matrix<double, N, 1>& w0,
                              const Eigen::Matrix<double, N, 1>& sigma0, double t_mid) {
  // c, a_i, b_i, sigma_i, w_i [, a_j, b_j for each other mode j present]
  constexpr int kMaxParameters = 2 * N + 3;
  constexpr int kMaxLinear = 2 * N + 1;
  std::vector<int> others;
  for (int j = 0; j < N; ++j) {
    if (j != i && w0(j) > 0.0) others.push_back(j);
  }
  const int np = 5 + 2 * static_cast<int>(others.size());
  using Vec = Eigen::Matrix<double, kMaxParameters, 1>;
  using Mat = Eigen::Matrix<double, kMaxParameters, kMaxParameters>;
  // Start from the constant-amplitude linear fit at w0.
  Vec p = Vec::Zero();
  p(3) = sigma0(i);
  p(4) = w0(i);
  // The other modes' terms, their sigma and w held: the same at every
  // evaluation, so computed once.
  std::vector<std::vector<double>> other_c(others.size()), other_s(others.size());
  for (std::size_t o = 0; o < others.size(); ++o) {
    const int j = others[o];
    other_c[o].reserve(t.size());
    other_s[o].reserve(t.size());
    for (double tk : t) {
      const double tau = tk - t_mid;
      const double ej = std::exp(sigma0(j) * tau);
      other_c[o].push_back(ej * std::cos(w0(j) * tau));
      other_s[o].push_back(ej * std::sin(w0(j) * tau));
    }
  }
  auto residual_and_normal = [&](const Vec& q, Mat* jtj, Vec* jtr) {
    double rss = 0.0;
    if (jtj != nullptr) {
      jtj->setZero();
      jtr->setZero();
    }
    Vec g = Vec::Zero();
    for (std::size_t k = 0; k < t.size(); ++k) {
      const double tau = t[k] - t_mid;
      const double ei = std::exp(q(3) * tau);
      const double ci = std::cos(q(4) * tau), si = std::sin(q(4) * tau);
      const double osc = q(1) * ci + q(2) * si;
      double model = q(0) + ei * osc;
      g(0) = 1.0;
      g(1) = ei * ci;
      g(2) = ei * si;
      g(3) = tau * ei * osc;
      g(4) = tau * ei * (q(2) * ci - q(1) * si);
      for (std::size_t o = 0; o < others.size(); ++o) {
        const int c = 5 + 2 * static_cast<int>(o);
        g(c) = other_c[o][k];
        g(c + 1) = other_s[o][k];
        model += q(c) * g(c) + q(c + 1) * g(c + 1);
      }
      const double r = y[k] - model;
      rss += r * r;
      if (jtj != nullptr) {
        jtj->noalias() += g * g.transpose();
        *jtr += g * r;
      }
    }
    return rss;
  };
  // The linear coefficients first (sigma and w held): one Gauss-Newton step
  // restricted to them is exact.
  {
    Mat jtj;
    Vec jtr;
    residual_and_normal(p, &jtj, &jtr);
    int lin[static_cast<std::size_t>(kMaxLinear)] = {0, 1, 2};
    for (int r = 3; r < kMaxLinear; ++r) lin[r] = r + 2;
    const int nl = 3 + 2 * static_cast<int>(others.size());
    Eigen::Matrix<double, kMaxLinear, kMaxLinear> a;
    Eigen::Matrix<double, kMaxLinear, 1> b;
    for (int r = 0; r < nl; ++r) {
      b(r) = jtr(lin[r]);
      for (int c2 = 0; c2 < nl; ++c2) a(r, c2) = jtj(lin[r], lin[c2]);
    }
    const Eigen::VectorXd dx = a.topLeftCorner(nl, nl).ldlt().solve(b.head(nl));
    for (int r = 0; r < nl; ++r) p(lin[r]) += dx(r);
  }
  DampedFit out;
  double rss = residual_and_normal(p, nullptr, nullptr);
  for (int iteration = 0; iteration < 30; ++iteration) {
    Mat jtj;
    Vec jtr;
    residual_and_normal(p, &jtj, &jtr);
    const Eigen::VectorXd step = jtj.topLeftCorner(np, np).ldlt().solve(jtr.head(np));
    // Halve the step until the residual does not grow.
    double scale = 1.0;
    Vec trial = p;
    double trial_rss = rss;
    for (int halving = 0; halving < 20; ++halving, scale *= 0.5) {
      trial = p;
      trial.head(np) += scale * step;
      trial_rss = residual_and_normal(trial, nullptr, nullptr);
      if (trial_rss <= rss) break;
    }
    if (!(trial_rss <= rss)) break;
    const bool small = std::abs(trial(4) - p(4)) <= 1e-13 * std::abs(p(4)) &&
                       std::abs(trial(3) - p(3)) <= 1e-13 * (std::abs(p(3)) + 1e-6);
    p = trial;
    rss = trial_rss;
    if (small) break;
  }
  out.omega = p(4);
  out.sigma = p(3);
  out.amplitude = std::hypot(p(1), p(2));
  out.converged = std::isfinite(out.omega) && std::isfinite(out.sigma) && out.omega > 0.0;
  return out;
}

}  // namespace

ErrorStats trajectory_errors(const Trajectory& tr, const Trajectory& reference) {
  ErrorStats e;
  // One value per State value: the reference's, or the trajectory's if the
  // reference has none.
  const std::size_t values = !reference.q.empty() ? reference.q.front().values().size()
                             : !tr.q.empty()      ? tr.q.front().values().size()
                                                  : 0;
  PerCoordinate sum_sq(values, 0.0);
  e.rms.assign(values, 0.0);
  e.max.assign(values, 0.0);
  e.rms_normalized.assign(values, 0.0);
  e.max_normalized.assign(values, 0.0);
  e.peak.assign(values, 0.0);
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const std::span<const double> r = reference.q[k].values();
    const std::span<const double> q = tr.q[k].values();
    for (std::size_t c = 0; c < values; ++c) {
      const double d = std::abs(q[c] - r[c]);
      sum_sq[c] += d * d;
      e.max[c] = std::max(e.max[c], d);
      e.peak[c] = std::max(e.peak[c], std::abs(r[c]));
    }
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, tr.t.size()));
  for (std::size_t c = 0; c < values; ++c) {
    e.rms[c] = std::sqrt(sum_sq[c] / n);
    e.rms_normalized[c] = e.peak[c] > 0.0 ? e.rms[c] / e.peak[c] : kNaN;
    e.max_normalized[c] = e.peak[c] > 0.0 ? e.max[c] / e.peak[c] : kNaN;
  }
  return e;
}

EnergyDrift energy_drift(const Parameters& p, const Trajectory& tr) {
  EnergyDrift d;
  if (tr.q.empty()) return d;
  const double e0 = energy(p, tr.q.front());
  const double scale = e0 > 0.0 ? e0 : 1.0;
  for (const State& s : tr.q) {
    d.max_abs = std::max(d.max_abs, std::abs(energy(p, s) - e0) / scale);
  }
  d.final_value = (energy(p, tr.q.back()) - e0) / scale;
  return d;
}

EnergyDrift energy_error(const Parameters& p, const Trajectory& tr, const Trajectory& reference) {
  EnergyDrift d;
  if (tr.q.empty() || reference.q.size() != tr.q.size()) return d;
  double scale = energy(p, tr.q.front());
  if (!(scale > 0.0)) {
    for (const State& s : reference.q) scale = std::max(scale, energy(p, s));
  }
  if (!(scale > 0.0)) scale = 1.0;
  for (std::size_t k = 0; k < tr.q.size(); ++k) {
    d.max_abs =
        std::max(d.max_abs, std::abs(energy(p, tr.q[k]) - energy(p, reference.q[k])) / scale);
  }
  d.final_value = (energy(p, tr.q.back()) - energy(p, reference.q.back())) / scale;
  return d;
}

Eigen::VectorXd damping_ratio(const ModalFit& fit) {
  return -fit.growth_rate.cwiseQuotient(fit.omega);
}

namespace {

template <int N>
ModalFit fit_modes_of(const ModalSolution& modes, const Trajectory& tr, std::size_t max_samples) {
  using VecN = Eigen::Matrix<double, N, 1>;
  ModalFit fit;
  fit.omega = VecN::Constant(kNaN);
  fit.amplitude = VecN::Zero();
  fit.growth_rate = VecN::Constant(kNaN);
  if (tr.t.size() < 16) return fit;
  const ModalSamples<N> s = modal_samples<N>(modes, tr, max_samples);
  const std::size_t n = s.t.size();
  const double span = s.t.back() - s.t.front();
  if (!(span > 0.0)) return fit;

  // Each mode's frequency is searched within 15 % of the eigen-solution's
  // (a 60 degree swing lowers it by 7 %), and never past the midpoint to a
  // neighbouring mode (the modes ascend), so that two cannot swap. The scan
  // uses every `scan_stride`-th sample, still 8 per period of the fastest
  // mode, then Brent's method refines on all of them.
  const VecN guess = modes.omega;
  VecN w = guess;
  double lo[static_cast<std::size_t>(N)], hi[static_cast<std::size_t>(N)];
  for (int i = 0; i < N; ++i) {
    lo[i] = 0.85 * guess(i);
    hi[i] = 1.15 * guess(i);
    if (i > 0) lo[i] = std::max(0.5 * (guess(i - 1) + guess(i)), lo[i]);
    if (i + 1 < N) hi[i] = std::min(0.5 * (guess(i) + guess(i + 1)), hi[i]);
  }
  const double grid = std::numbers::pi / (4.0 * span);  // a quarter of the main lobe
  const double sample_dt = span / static_cast<double>(n - 1);
  const double fastest_period = 2 * std::numbers::pi / (1.15 * guess.maxCoeff());
  const std::size_t scan_stride =
      std::clamp<std::size_t>(static_cast<std::size_t>(fastest_period / (8 * sample_dt)), 1,
                              std::max<std::size_t>(1, n / 256));
  // The other modes' bases at their current frequencies, for mode i's search.
  const auto hold_others = [&](int i, std::vector<FixedMode>& bases) {
    bases.clear();
    bases.reserve(N);
    HeldModes<N> held{};
    for (int j = 0; j < N; ++j) {
      if (j == i) continue;
      bases.push_back(fixed_mode(s.t, j, w(j)));
      held[static_cast<std::size_t>(j)] = &bases.back();
    }
    return held;
  };
  std::vector<FixedMode> bases;
  for (int i = 0; i < N; ++i) {
    if (!(guess(i) > 0.0)) continue;
    const HeldModes<N> held = hold_others(i, bases);
    // On the scan's subset of samples.
    auto coarse = [&](double wi) {
      VecN trial = w;
      trial(i) = wi;
      return sinusoid_fit<N>(s.t, s.eta[i], trial, nullptr, scan_stride, held);
    };
    double best = w(i);
    double best_residual = coarse(best);
    for (double wi = lo[i]; wi <= hi[i]; wi += grid) {
      const double r = coarse(wi);
      if (r < best_residual) {
        best = wi;
        best_residual = r;
      }
    }
    w(i) = best;
  }
  // Refine both on every sample, twice: each fit sees the other mode at its
  // refined frequency.
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < N; ++i) {
      if (!(guess(i) > 0.0)) continue;
      const HeldModes<N> held = hold_others(i, bases);
      auto residual = [&](double wi) {
        VecN trial = w;
        trial(i) = wi;
        return sinusoid_fit<N>(s.t, s.eta[i], trial, nullptr, 1, held);
      };
      const double step = pass == 0 ? grid : grid / 8;
      w(i) = boost::math::tools::brent_find_minima(residual, w(i) - step, w(i) + step,
                                                   std::numeric_limits<double>::digits / 2)
                 .first;
    }
  }

  VecN own = VecN::Zero();
  for (int i = 0; i < N; ++i) {
    VecN a;
    sinusoid_fit<N>(s.t, s.eta[i], w, &a);
    own(i) = a(i);
  }
  const double largest = own.maxCoeff();
  bool present[static_cast<std::size_t>(N)];
  for (int i = 0; i < N; ++i) present[i] = guess(i) > 0.0 && own(i) > 1e-6 * largest;

  // Last, each mode as a damped sinusoid, e^(sigma t) (a cos wt + b sin wt),
  // by Gauss-Newton from the frequencies above: a linear one-step integrator
  // turns each mode of a linear system into exactly that, so neither the
  // frequency nor the growth rate is biased by a changing amplitude (a
  // constant-amplitude fit is off by ~(sigma T)^2 in frequency).
  VecN sigma = VecN::Zero();
  const double t_mid = 0.5 * (tr.t.front() + tr.t.back());  // the amplitudes' time
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < N; ++i) {
      if (!present[i]) continue;
      const DampedFit d = damped_sinusoid_fit<N>(s.t, s.eta[i], i, w, sigma, t_mid);
      if (!d.converged) continue;
      w(i) = d.omega;
      sigma(i) = d.sigma;
      own(i) = d.amplitude;
    }
  }
  for (int i = 0; i < N; ++i) {
    if (!present[i]) continue;  // absent or static
    fit.omega(i) = w(i);
    fit.amplitude(i) = own(i);
    fit.growth_rate(i) = sigma(i);
  }
  return fit;
}

}  // namespace

ModalFit fit_modes(const ModalSolution& modes, const Trajectory& tr, std::size_t max_samples) {
  return modes.count() == 2 ? fit_modes_of<2>(modes, tr, max_samples)
                            : fit_modes_of<3>(modes, tr, max_samples);
}

double precession_rate(const Parameters& p, const Trajectory& tr) {
  if (p.joint != Joint::kBall || tr.t.size() < 2) return kNaN;
  // Least squares of the unwrapped azimuth (modulo pi: the plane's two
  // directions are one) against t, about the means.
  const double t_mean = 0.5 * (tr.t.front() + tr.t.back());
  double previous = swing_plane_azimuth(p, tr.q.front());
  double unwrapped = previous;
  double sum_t = 0.0, sum_a = 0.0, sum_tt = 0.0, sum_ta = 0.0;
  const double n = static_cast<double>(tr.t.size());
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double a = swing_plane_azimuth(p, tr.q[k]);
    double step = a - previous;
    step -= std::numbers::pi * std::round(step / std::numbers::pi);
    unwrapped += step;
    previous = a;
    const double tk = tr.t[k] - t_mean;
    sum_t += tk;
    sum_a += unwrapped;
    sum_tt += tk * tk;
    sum_ta += tk * unwrapped;
  }
  const double denominator = sum_tt - sum_t * sum_t / n;
  if (!(denominator > 0.0)) return kNaN;
  return (sum_ta - sum_t * sum_a / n) / denominator;
}

}  // namespace modalbench
