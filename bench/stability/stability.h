// The stability boundary of a scheme (docs/model.md, section 9): the
// largest step at which it stays stable over a scenario's duration, found by
// bracketing and bisection in log dt, with the growth test that decides each
// trial and the theory of the schemes the variants use.
#pragma once

#include <complex>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/model.h"
#include "engines/engine.h"
#include "scenarios/scenario.h"

namespace modalbench::stability {

/// One trial's integrator: built for a dt at the scenario's initial state;
/// each step() advances one step and returns the new state. The search
/// takes it in this form so that core's own schemes and the engines are
/// searched by the same code.
class Stepper {
 public:
  virtual ~Stepper() = default;
  virtual PlanarState step() = 0;
};

/// Builds a stepper for `scenario` at `dt`.
using StepperFactory = std::function<std::unique_ptr<Stepper>(const Scenario& scenario, double dt)>;

/// A core scheme as a function of (parameters, state, dt, t).
using CoreStep = PlanarState (*)(const Parameters&, const PlanarState&, double, double);

/// A factory stepping `step` (e.g. semi_implicit_euler_step) from the
/// scenario's initial state, at times k dt.
StepperFactory core_stepper(CoreStep step);

/// How one trial ended.
enum class Outcome {
  kStable,    ///< ran the duration, no growth
  kGrowing,   ///< ran the duration (or part), the fitted one-step map grows
  kDiverged,  ///< a non-finite state or |theta|, |x| beyond kDivergenceLimit
  kCrashed,   ///< the engine's process died of a signal (an engine blow-up)
  kFailed,    ///< the engine refused, threw or its process failed otherwise
  /// grows past the limit by less than the fit resolves (a run too short):
  /// no verdict
  kUndecided,
};

const char* outcome_name(Outcome o);
/// kStable only.
inline bool is_stable(Outcome o) { return o == Outcome::kStable; }

/// The growth test's measurements on one trajectory.
struct Growth {
  /// Spectral radius of the one-step map fitted to the trajectory (the
  /// amplification matrix of a linear scheme): the largest |eigenvalue|.
  double spectral_radius = 0.0;
  /// spectral_radius^steps: how much the fastest-growing component grows
  /// over the run.
  double run_growth = 0.0;
  /// The energy norm's largest value over the last quarter of the run over
  /// its largest over the first quarter (reported, not tested: a stable
  /// scheme's swing alone moves it).
  double envelope_ratio = 0.0;
  bool growing = false;  ///< run_growth above kGrowthLimit
  /// The resolution of run_growth: N times the standard error of the
  /// fitted radius (the least squares' variance of the map, from its
  /// residuals, carried to the largest eigenvalue by its perturbation).
  double resolution = 0.0;
  /// growing, but resolution above kGrowthLimit - 1 and run_growth within
  /// it of the limit: the run is too short for the fit to tell growth of the
  /// limit's size from its own error.
  bool undecided = false;
};

/// A trial is growing when its fitted map grows the fastest component by
/// more than this factor over the run (0.01 %; the fit's own noise in the
/// linear regime is below 2e-6 over a run: docs/model.md, section 9).
inline constexpr double kGrowthLimit = 1.0 + 1e-4;

/// The amplitude of a trial: the scenario's initial state (and forcing)
/// scaled by this, into the linear regime where the theory holds and the
/// fitted map is the scheme's amplification matrix.
inline constexpr double kLinearScale = 1e-3;

/// `s` with its initial state and its forcing amplitudes (F0, T0) scaled
/// by `scale`: the same system, the same dt and duration.
Scenario scaled(const Scenario& s, double scale);

/// The growth test (docs/model.md, section 9) on states s_0..s_N at times
/// k dt: the one-step map s_{k+1} = A s_k (augmented by sin and cos of
/// Omega t when forced) fitted by least squares, each pair weighted by
/// 1 / |s_k|, in coordinates scaled by the linearised energy norm.
Growth measure_growth(const Parameters& p, const std::vector<PlanarState>& states, double dt);

struct Trial {
  double dt = 0.0;
  Outcome outcome = Outcome::kFailed;
  std::int64_t steps = 0;  ///< steps taken
  Growth growth;
  std::string message;  ///< why, for diverged, crashed and failed
};

/// Runs one trial in this process: `steps` of `dt` (the scenario's
/// duration, at most `max_steps`), stopping at divergence, then the growth
/// test. The scenario is taken as given (the search's callers scale it).
/// Throws what the factory throws.
Trial run_trial(const Scenario& scenario, const StepperFactory& factory, double dt,
                std::int64_t max_steps);

struct SearchSettings {
  double tolerance = 0.01;    ///< the bracket's final hi / lo - 1
  double factor = 4.0;        ///< the bracketing's step in dt
  int max_bracket_tries = 8;  ///< trials while looking for the other side
  /// dt never above duration / min_steps: fewer steps say nothing of
  /// stability over the duration.
  std::int64_t min_steps = 10;
  /// dt never below duration / max_steps, and no trial longer.
  std::int64_t max_steps = 200'000;
  /// Each trial starts from scaled(scenario, amplitude_scale).
  double amplitude_scale = kLinearScale;
};

enum class SearchStatus {
  kFound,               ///< a stable dt and an unstable one within the tolerance
  kStableAtCap,         ///< stable up to duration / min_steps: dt_max is that cap
  kUnstableEverywhere,  ///< unstable at every dt tried, down to the lower limit or tries
  kFailed,              ///< a trial failed (not a verdict on stability): the search stopped
  /// a trial's growth was within the fit's resolution (a run too short to
  /// decide): the search stopped, its message says by how much
  kUndecided,
};

const char* status_name(SearchStatus s);

struct SearchResult {
  SearchStatus status = SearchStatus::kFound;
  std::optional<double> dt_max;       ///< largest stable dt found, s
  std::optional<double> dt_unstable;  ///< smallest unstable dt found, s
  std::vector<Trial> trials;          ///< in the order run
};

/// The trial at one dt, however it is run (in this process, or forked).
using TrialFunction = std::function<Trial(double dt)>;

/// The search: the scenario's dt first (clamped into [duration / max_steps,
/// duration / min_steps]), then up or down by `factor` until both a stable
/// and an unstable dt are known (or the tries or limits run out), then
/// bisection of the bracket at its geometric mean until hi / lo <= 1 +
/// tolerance.
SearchResult search(const Scenario& scenario, const TrialFunction& trial,
                    const SearchSettings& settings = {});

/// The boundary the theory gives for a variant's scheme on `p`'s linearised
/// system, as omega_2 h (omega_2 the highest natural frequency, |lambda| of
/// the damped system); nullopt where no theory is known; 0 for a scheme
/// unstable at every step (explicit Euler undamped).
struct Theory {
  std::optional<double> omega_dt;  ///< omega_2 h at the boundary
  std::string formula;             ///< how it was computed, one line
};
Theory theory(const Variant& variant, const Parameters& p);

/// The semi-implicit Euler boundary of one mode (omega, zeta) as omega h:
/// 2 sqrt(zeta^2 + 1) - 2 zeta with the damping explicit, + 2 zeta implicit.
double semi_implicit_euler_boundary(double zeta, DampingScheme damping);

/// The boundary of an s-stage explicit Runge-Kutta scheme of order s
/// (1 <= s <= 4; its stability function the Taylor polynomial of e^z of
/// degree s) for the eigenvalue `lambda`: the largest h with |R(lambda h)|
/// <= 1 from 0 on; 0 when |R| > 1 for every small h.
double runge_kutta_boundary(int order, std::complex<double> lambda);

}  // namespace modalbench::stability
