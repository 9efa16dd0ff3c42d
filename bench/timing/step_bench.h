// The step/, step_readback/, engine_step/ and floor/ benchmarks of
// modalbench-bench, registered from the engine registry and the built-in
// scenarios: a new adapter gets its benchmarks with no change here.
#pragma once

#include <span>

namespace modalbench::timing {

/// Whether a timed run goes back to the scenario's initial state after each
/// scenario duration (the default) or runs on (to check that it does not
/// matter).
enum class Reset { kEveryDuration, kNever };

/// Registers, for every registered engine variant:
/// - step/<engine>:<variant>/<scenario>: one adapter step() per iteration,
///   on every built-in scenario at its default dt, and
///   step/<engine>:<variant>/paper/dt=<dt> at each of `sweep_dts`;
/// - step_readback/<engine>:<variant>/paper: step() and state();
/// - engine_step/<engine>:<variant>/paper: Simulation::engine_steps;
/// - overhead/<engine>:<variant>/paper: step() and engine_steps in
///   alternating blocks, with counters step_ns, engine_step_ns and
///   step_over_engine (the ratio measured side by side);
/// and floor/rk4/<scenario>, floor/semi-implicit-euler/<scenario>.
/// Counters: items_per_second (steps), real_time_factor, dt, resets.
void register_step_benchmarks(std::span<const double> sweep_dts, Reset reset);

}  // namespace modalbench::timing
