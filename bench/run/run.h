// The harness's accuracy run: builds a scenario in an engine variant, steps
// it to the end, and measures it against the nonlinear reference and the
// eigen-solution (docs/model.md, how accuracy is measured).
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bench/records/variant_info.h"
#include "core/error.h"
#include "core/metrics.h"
#include "core/modal.h"
#include "core/reference.h"
#include "engines/registry.h"
#include "scenarios/scenario.h"

namespace modalbench {

/// A run refused by its engine: the scenario cannot be built as specified.
/// The command-line tools exit 2 on it, as on any bad input.
class RefusedError : public InputError {
 public:
  using InputError::InputError;
};

/// What a run compares with, for one scenario and step, sampled at the
/// nominal step times t_k = k dt (k = 0..N) or at an engine's own: the
/// nonlinear reference, the eigen-solution and the reference's modal fit.
/// Every variant run on the same scenario and dt shares them (a sweep builds
/// them once); `run` builds the same ones when it is given none, so that
/// sharing never changes a result.
struct References {
  Parameters parameters;
  State initial;
  double dt = 0.0;
  std::vector<double> times;     ///< k dt, k = 0..N, or an engine's own step times
  NonlinearReference reference;  ///< covers `times`, and one step beyond k dt's
  ModalResponse linear;
  Trajectory reference_samples;  ///< at `times`
  Trajectory linear_samples;     ///< at `times`
  ModalFit reference_fit;        ///< fit_modes of the reference at k dt

  /// Builds them for `scenario` at `dt`, at t_k = k dt. The reference reaches
  /// (N + 1) dt, so that an engine clock that sums dt N times, and so drifts
  /// from N dt by round-off, is still covered. Throws InputError for a run
  /// too long.
  static std::shared_ptr<const References> make(const Scenario& scenario, double dt);
  /// Builds them at any `times` (an engine's own, from s0 at time 0), the
  /// reference integrated to the last of them.
  static std::shared_ptr<const References> at(const Parameters& p, const State& s0, double dt,
                                              std::vector<double> times);
  /// The same reference, eigen-solution and fit, sampled at `times` (as many
  /// as this has, each within the reference's span): what an engine whose
  /// clock drifts from k dt by round-off is compared with. Nothing is
  /// integrated again. Where every time is within kLargestTaylorShift /
  /// omega of its k dt (omega the fastest of the modes and the forcing), each
  /// sample is its k dt one moved along its derivative, exact to ~1e-17
  /// relative; otherwise the reference and the solution are evaluated there.
  std::shared_ptr<const References> resampled(std::vector<double> times) const;

  /// The largest omega h of a shift that resampled() takes to first order.
  static constexpr double kLargestTaylorShift = 1e-8;
};

struct RunSettings {
  double dt = 0.0;  ///< the step; the scenario's when 0
  EngineOptions options;
  /// Built beforehand for this scenario and dt, or null: run() builds what
  /// it needs.
  std::shared_ptr<const References> references;
};

struct RunResult {
  std::string engine;
  std::string variant;
  Scenario scenario;
  double dt = 0.0;
  std::int64_t steps = 0;  ///< steps taken (fewer than planned if diverged)
  std::int64_t planned_steps = 0;
  double wall_seconds = 0.0;  ///< the stepping loop alone, reading the state each step
  bool diverged = false;
  double diverged_at = 0.0;  ///< simulated time of the first divergent state, s
  EngineInfo engine_info;
  /// The variant as its results record it; none for a scored trajectory's
  /// tool until the scorer says what it knows of it.
  std::optional<VariantInfo> variant_info;
  EngineOptions engine_options;  ///< as given (`--engine-opt`, a sweep's tables)
  Trajectory trajectory;         ///< every step, starting with the initial state
  /// What the trajectory was compared with, at its times (shared, not copied).
  std::shared_ptr<const References> references;
  const Trajectory& reference() const { return references->reference_samples; }
  const Trajectory& linear() const { return references->linear_samples; }
  ErrorStats vs_nonlinear;
  ErrorStats vs_linear;
  EnergyDrift energy;
  ModalSolution modes;
  ModalFit measured;       ///< from the engine's trajectory
  ModalFit reference_fit;  ///< the same estimator on the nonlinear reference
  double reference_energy_error = 0.0;
  /// The ball joint's largest |Simulation::spin()| over the run, rad/s (0
  /// for the hinge, which has none).
  double spin_max_abs = 0.0;
  /// The ball joint's swing-plane precession rate (core's precession_rate)
  /// of the trajectory and of the reference over the same times, rad/s;
  /// NaN for the hinge.
  double precession_rate = std::numeric_limits<double>::quiet_NaN();
  double reference_precession_rate = std::numeric_limits<double>::quiet_NaN();
  /// Largest |drift| over the run, for maximal-coordinate engines.
  std::optional<ConstraintDrift> constraint_drift;
  std::vector<std::pair<std::string, double>> engine_statistics;
  /// What the engine printed on stdout and stderr while it built the model
  /// (warnings), kept so that the caller decides where it goes.
  std::string engine_output;
};

/// Runs `f` with the process's stdout and stderr (file descriptors 1 and 2)
/// sent to a temporary file, and returns what was written there. Engines
/// print warnings of their own when they build a model; this keeps them out
/// of the harness's output. Captures are serialised process-wide.
std::string capture_output(const std::function<void()>& f);

/// `text` (an engine's output) as one line: its first non-empty line, without
/// terminal colour codes, and how many lines there were; "" if none.
std::string one_line_summary(const std::string& text);

/// Measures `r.trajectory` (its times and states, the initial state first,
/// every state finite; `r.scenario`, `r.dt` set) against both references:
/// fills in `references`, the errors, the energy drift and both modal fits,
/// the metrics of docs/model.md section 7. `nominal`, when it covers exactly
/// the trajectory's times (to round-off), is sampled; otherwise references
/// are built at those times. What `run` does after stepping, and what
/// `modalbench score` does with a trajectory another tool wrote.
void measure(RunResult& r, const std::shared_ptr<const References>& nominal);

/// What the results record of `ev`: its declared scheme, order, precision,
/// options and description, and the engine's version.
VariantInfo describe(const EngineVariant& ev);

/// Runs `variant` on `scenario`. Throws RefusedError when the engine refuses
/// the scenario, InputError for bad settings.
RunResult run(const EngineVariant& variant, const Scenario& scenario, const RunSettings& settings);

}  // namespace modalbench
