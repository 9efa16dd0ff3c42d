#include "core/metrics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <boost/math/tools/minima.hpp>

namespace modalbench {

namespace {

PerCoordinate as_array(const State& s) { return {s.theta, s.x, s.thetadot, s.xdot}; }

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Samples of the two modal coordinates, decimated.
struct ModalSamples {
  std::vector<double> t;
  std::vector<double> eta[2];
};

ModalSamples modal_samples(const ModalSolution& modes, const Trajectory& tr,
                           std::size_t max_samples) {
  const std::size_t n = tr.t.size();
  const std::size_t stride = std::max<std::size_t>(1, (n + max_samples - 1) / max_samples);
  const Eigen::Matrix2d inverse = modes.shapes.inverse();
  ModalSamples out;
  for (std::size_t k = 0; k < n; k += stride) {
    const Eigen::Vector2d eta = inverse * Eigen::Vector2d(tr.q[k].theta, tr.q[k].x);
    out.t.push_back(tr.t[k]);
    out.eta[0].push_back(eta(0));
    out.eta[1].push_back(eta(1));
  }
  return out;
}

/// Least-squares fit of y over [begin, end) by c0 + sum_j a_j cos(w_j t) +
/// b_j sin(w_j t) for the frequencies w (those > 0), on every `stride`-th
/// sample. Returns the residual sum of squares and, through `amplitudes`,
/// hypot(a_j, b_j).
double sinusoid_fit(const std::vector<double>& t, const std::vector<double>& y, std::size_t begin,
                    std::size_t end, const Eigen::Vector2d& w,
                    Eigen::Vector2d* amplitudes = nullptr, std::size_t stride = 1) {
  constexpr int kMax = 5;
  int columns = 1;
  int column_of[2] = {-1, -1};
  for (int j = 0; j < 2; ++j) {
    if (w(j) > 0.0) {
      column_of[j] = columns;
      columns += 2;
    }
  }
  Eigen::Matrix<double, kMax, kMax> ata = Eigen::Matrix<double, kMax, kMax>::Zero();
  Eigen::Matrix<double, kMax, 1> aty = Eigen::Matrix<double, kMax, 1>::Zero();
  double yty = 0.0;
  Eigen::Matrix<double, kMax, 1> basis = Eigen::Matrix<double, kMax, 1>::Zero();
  for (std::size_t k = begin; k < end; k += stride) {
    basis(0) = 1.0;
    for (int j = 0; j < 2; ++j) {
      if (column_of[j] < 0) continue;
      basis(column_of[j]) = std::cos(w(j) * t[k]);
      basis(column_of[j] + 1) = std::sin(w(j) * t[k]);
    }
    ata.topLeftCorner(columns, columns).noalias() +=
        basis.head(columns) * basis.head(columns).transpose();
    aty.head(columns) += basis.head(columns) * y[k];
    yty += y[k] * y[k];
  }
  const Eigen::VectorXd c = ata.topLeftCorner(columns, columns).ldlt().solve(aty.head(columns));
  if (amplitudes != nullptr) {
    for (int j = 0; j < 2; ++j) {
      (*amplitudes)(j) = column_of[j] < 0 ? 0.0 : std::hypot(c(column_of[j]), c(column_of[j] + 1));
    }
  }
  return std::max(0.0, yty - c.dot(aty.head(columns)));
}

}  // namespace

ErrorStats trajectory_errors(const Trajectory& tr, const Trajectory& reference) {
  ErrorStats e;
  PerCoordinate sum_sq{};
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const PerCoordinate r = as_array(reference.q[k]);
    const PerCoordinate q = as_array(tr.q[k]);
    for (std::size_t c = 0; c < 4; ++c) {
      const double d = std::abs(q[c] - r[c]);
      sum_sq[c] += d * d;
      e.max[c] = std::max(e.max[c], d);
      e.peak[c] = std::max(e.peak[c], std::abs(r[c]));
    }
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, tr.t.size()));
  for (std::size_t c = 0; c < 4; ++c) {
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

ModalFit fit_modes(const ModalSolution& modes, const Trajectory& tr, std::size_t max_samples) {
  ModalFit fit;
  fit.omega = Eigen::Vector2d::Constant(kNaN);
  fit.amplitude = Eigen::Vector2d::Zero();
  fit.growth_rate = Eigen::Vector2d::Constant(kNaN);
  if (tr.t.size() < 16) return fit;
  const ModalSamples s = modal_samples(modes, tr, max_samples);
  const std::size_t n = s.t.size();
  const double span = s.t.back() - s.t.front();
  if (!(span > 0.0)) return fit;

  // Each mode's frequency is searched within 15 % of the eigen-solution's
  // (a 60 degree swing lowers it by 7 %), and never past the midpoint to the
  // other mode, so that the two cannot swap. The scan uses every
  // `scan_stride`-th sample, still 8 per period of the fastest mode, then
  // Brent's method refines on all of them.
  const Eigen::Vector2d guess = modes.omega;
  Eigen::Vector2d w = guess;
  const double mid = 0.5 * (guess(0) + guess(1));
  const double lo[2] = {0.85 * guess(0), std::max(mid, 0.85 * guess(1))};
  const double hi[2] = {std::min(mid, 1.15 * guess(0)), 1.15 * guess(1)};
  const double grid = std::numbers::pi / (4.0 * span);  // a quarter of the main lobe
  const double sample_dt = span / static_cast<double>(n - 1);
  const double fastest_period = 2 * std::numbers::pi / (1.15 * guess.maxCoeff());
  const std::size_t scan_stride =
      std::clamp<std::size_t>(static_cast<std::size_t>(fastest_period / (8 * sample_dt)), 1,
                              std::max<std::size_t>(1, n / 256));
  for (int i = 0; i < 2; ++i) {
    if (!(guess(i) > 0.0)) continue;
    // On the scan's subset of samples.
    auto coarse = [&](double wi) {
      Eigen::Vector2d trial = w;
      trial(i) = wi;
      return sinusoid_fit(s.t, s.eta[i], 0, n, trial, nullptr, scan_stride);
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
    for (int i = 0; i < 2; ++i) {
      if (!(guess(i) > 0.0)) continue;
      auto residual = [&](double wi) {
        Eigen::Vector2d trial = w;
        trial(i) = wi;
        return sinusoid_fit(s.t, s.eta[i], 0, n, trial);
      };
      const double step = pass == 0 ? grid : grid / 8;
      w(i) = boost::math::tools::brent_find_minima(residual, w(i) - step, w(i) + step,
                                                   std::numeric_limits<double>::digits / 2)
                 .first;
    }
  }

  Eigen::Vector2d own = Eigen::Vector2d::Zero();
  for (int i = 0; i < 2; ++i) {
    Eigen::Vector2d a;
    sinusoid_fit(s.t, s.eta[i], 0, n, w, &a);
    own(i) = a(i);
  }
  const double largest = own.maxCoeff();
  for (int i = 0; i < 2; ++i) {
    if (!(guess(i) > 0.0) || !(own(i) > 1e-6 * largest)) continue;  // absent or static
    fit.omega(i) = w(i);
    fit.amplitude(i) = own(i);
    // Growth rate from the amplitudes of the two halves, each at least two
    // periods long.
    if (span / 2 >= 2 * 2 * std::numbers::pi / w.minCoeff()) {
      Eigen::Vector2d first, second;
      sinusoid_fit(s.t, s.eta[i], 0, n / 2, w, &first);
      sinusoid_fit(s.t, s.eta[i], n / 2, n, w, &second);
      const double dt_halves = s.t[(n / 2 + n) / 2] - s.t[n / 4];
      fit.growth_rate(i) = std::log(second(i) / first(i)) / dt_halves;
    }
  }
  return fit;
}

}  // namespace modalbench
