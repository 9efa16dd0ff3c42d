// The harness's accuracy run: builds a scenario in an engine variant, steps
// it to the end, and measures it against the nonlinear reference and the
// eigen-solution (docs/model.md, how accuracy is measured).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/metrics.h"
#include "core/modal.h"
#include "engines/registry.h"
#include "scenarios/scenario.h"

namespace modalbench {

/// A run refused by its engine: the scenario cannot be built as specified.
/// The command-line tools exit 2 on it, as on any bad input.
class RefusedError : public InputError {
 public:
  using InputError::InputError;
};

struct RunSettings {
  double dt = 0.0;  ///< the step; the scenario's when 0
  EngineOptions options;
};

/// The most steps one run takes: it keeps three trajectories of that many
/// states and times (about 3 GB at this limit).
inline constexpr std::int64_t kMaxSteps = 25'000'000;

/// |theta| or |x| beyond this (rad, m), or a non-finite state, is divergence.
inline constexpr double kDivergenceLimit = 1e3;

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
  Trajectory trajectory;  ///< every step, starting with the initial state
  Trajectory reference;   ///< the nonlinear reference at the same times
  Trajectory linear;      ///< the eigen-solution at the same times
  ErrorStats vs_nonlinear;
  ErrorStats vs_linear;
  EnergyDrift energy;
  ModalSolution modes;
  ModalFit measured;       ///< from the engine's trajectory
  ModalFit reference_fit;  ///< the same estimator on the nonlinear reference
  double reference_energy_error = 0.0;
  /// Largest |drift| over the run, for maximal-coordinate engines.
  std::optional<ConstraintDrift> constraint_drift;
  std::vector<std::pair<std::string, double>> engine_statistics;
};

/// Runs `variant` on `scenario`. Throws RefusedError when the engine refuses
/// the scenario, InputError for bad settings.
RunResult run(const EngineVariant& variant, const Scenario& scenario, const RunSettings& settings);

}  // namespace modalbench
