// The frequency response of an engine variant (`modalbench frf`): the grid of
// forcing frequencies, the settle and fit spans, the least-squares harmonic
// fit, the resonance peaks, and one point of the response measured on an
// engine and on the nonlinear reference.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/model.h"
#include "engines/engine.h"
#include "scenarios/scenario.h"

namespace modalbench::frf {

/// One damped mode of the linearised system, from the eigenvalues of its
/// state-space matrix A = [[0, I], [-M^-1 K, -M^-1 C]]: lambda = -zeta omega
/// +- i omega sqrt(1 - zeta^2).
struct DampedMode {
  double omega = 0.0;         ///< |lambda|, rad/s
  double zeta = 0.0;          ///< -Re(lambda) / |lambda|
  double damped_omega = 0.0;  ///< Im(lambda) >= 0, rad/s (0 if overdamped)
  /// -Re(lambda) = zeta omega, 1/s (an overdamped mode: its slower root's)
  double decay_rate = 0.0;
};

/// The two damped modes, ascending in omega, from core/modal's damped
/// eigen-solution (solve_damped_modes). An overdamped pair of real
/// eigenvalues gives a mode with zeta >= 1 whose decay rate is the slower of
/// the two.
std::array<DampedMode, 2> damped_modes(const Parameters& p);

/// 1 / min(zeta_j omega_j): the slowest decay time of the damped modes, s;
/// infinite for an undamped system.
double slowest_decay_time(const Parameters& p);

/// The default grid of forcing frequencies, ascending, rad/s: log-spaced from
/// half the first natural frequency to 1.5 times the second (solve_modes),
/// plus points spaced evenly within +-3 half-power bandwidths 2 zeta omega of
/// each mode (within the grid's range).
std::vector<double> default_grid(const Parameters& p);
inline constexpr int kLogPoints = 20;   ///< log-spaced points of the default grid
inline constexpr int kModePoints = 13;  ///< extra points around each mode

/// The `--omega` list: comma-separated numbers, each finite and within
/// [limits::kMinForcingFrequency, limits::kMaxForcingFrequency], in any
/// order, none twice; returned ascending. Throws InputError naming --omega.
std::vector<double> parse_omega_list(const std::string& text);

/// How long one point runs: `settle` s from the linear steady state, then
/// `fit_periods` whole forcing periods over which the harmonic is fitted.
struct Spans {
  double settle = 0.0;  ///< s
  int fit_periods = 0;
  double fit = 0.0;  ///< fit_periods * 2 pi / Omega, s
};
inline constexpr double kSettleDecayTimes = 3.0;  ///< settle >= this many slowest decay times
inline constexpr double kSettlePeriods = 5.0;     ///< settle >= this many forcing periods
inline constexpr double kFitDecayTimes = 0.5;     ///< fit >= this many slowest decay times
inline constexpr int kFitPeriods = 10;            ///< fit >= this many forcing periods

/// The spans at forcing frequency `omega` for the damped system `p`:
/// settle = max(kSettleDecayTimes tau, kSettlePeriods T), fit = the fewest
/// whole periods T = 2 pi / omega covering max(kFitDecayTimes tau,
/// kFitPeriods T), tau = slowest_decay_time(p).
Spans spans(const Parameters& p, double omega);

/// c + a sin(omega t) + b cos(omega t) = c + amplitude sin(omega t + phase).
struct HarmonicFit {
  double offset = 0.0;
  double amplitude = 0.0;  ///< hypot(a, b) >= 0
  double phase = 0.0;      ///< atan2(b, a), in (-pi, pi]
};

/// The linear least-squares fit of c + a sin(omega t) + b cos(omega t) to
/// the samples (t_k, y_k) (Eigen, column-pivoting QR). Throws
/// std::invalid_argument for fewer than 3 samples or spans of unequal length.
HarmonicFit fit_harmonic(std::span<const double> t, std::span<const double> y, double omega);

/// The amplitude and phase at Omega of theta and x.
struct Response {
  HarmonicFit theta;
  HarmonicFit x;
};

/// How a point ended.
enum class Status { kOk, kDiverged, kCrashed, kTimedOut, kFailed };
const char* status_name(Status s);

/// One point of the frequency response, measured.
struct Point {
  double omega = 0.0;
  Status status = Status::kOk;
  std::string message;  ///< why, for a point that is not ok
  Response engine;
  Response reference;
  std::int64_t steps = 0;  ///< engine steps taken
};

/// The scenario of one point: `s` with Omega set to `omega`.
Scenario at_omega(const Scenario& s, double omega);

/// The initial state of a point: the exact linear steady state at t = 0,
/// theta = A sin(phi), thetadot = omega A cos(phi), the same for x.
PlanarState steady_initial_state(const Parameters& p, double omega);

/// Runs one point in this process: builds `s` at `omega` in the engine
/// variant at `dt`, starts it on steady_initial_state, steps it through
/// spans(), and fits its theta and x over the fit span at the engine's own
/// times; integrates the nonlinear reference from the same state and fits
/// it at the same times. Throws RefusedError when the engine refuses the
/// scenario, InputError for a run too long.
Point run_point(const EngineVariant& ev, const Scenario& s, double omega, double dt);

/// Steps a point would take at `omega` and `dt` (settle and fit).
std::int64_t point_steps(const Parameters& p, double omega, double dt);

/// A resonance peak of |theta| / (F0, or T0 when F0 is 0).
struct Peak {
  bool found = false;   ///< false: no interior maximum near the mode
  double omega = 0.0;   ///< rad/s
  double height = 0.0;  ///< rad/N (or rad/(N m))
};

/// The amplitude per unit forcing the peaks are of: F0, or T0 when F0 is 0.
double forcing_scale(const Parameters& p);

/// Per mode, the exact peak: |H(omega) f|_theta / forcing_scale maximised
/// by Brent's method on [omega_j (1 - 6 zeta_j), omega_j (1 + 6 zeta_j)]
/// (+-3 half-power bandwidths, kept apart from the other mode); not found
/// when the maximum is at the bracket's edge.
std::array<Peak, 2> exact_peaks(const Parameters& p);

/// Per mode, the sampled peak of `amplitude` (|theta|, NaN for a point
/// without a result) on the ascending `omega`: the largest point nearer
/// (in log omega) to that mode than to the other, refined by the parabola
/// through it and its two neighbours in (omega, log amplitude); not found
/// when the largest point has no neighbour on both sides with a result or
/// the parabola does not open downwards.
std::array<Peak, 2> sampled_peaks(const Parameters& p, std::span<const double> omega,
                                  std::span<const double> amplitude);

/// What the command runs, its inputs checked by the caller (bench/cli/frf.cc).
struct Settings {
  EngineVariant engine{};
  Scenario scenario;          ///< damping, forcing and dt as given; Omega set per point
  std::vector<double> omega;  ///< the grid, ascending
  bool default_grid = true;   ///< false: from --omega
  std::size_t jobs = 1;       ///< points at a time
  std::string out;            ///< the results folder: new, or an empty folder
  double timeout = 600.0;     ///< per point, s: a point that outlives it is timed_out
};

/// Checks what the command is asked (InputError, RefusedError: exit 2), then
/// runs every point in a child process forked from this one, `jobs` at a
/// time, and writes frf.csv and frf.json into `out`, whole or not at all.
/// Returns the exit code.
int run(const Settings& settings);

}  // namespace modalbench::frf
