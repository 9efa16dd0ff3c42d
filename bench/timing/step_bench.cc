// Timing per step: every registered engine variant on every built-in
// scenario, the harness's own cost beside the engine's, and the cost floor of
// the problem (core's integrators on the same equations).
#include "bench/timing/step_bench.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "bench/run/run.h"
#include "core/integrators.h"
#include "engines/registry.h"

namespace modalbench::timing {
namespace {

// A timed run goes on for millions of steps, far past the scenario's
// duration. So that it times the scenario's motion and not wherever a long
// run drifts to (a growing explicit-Euler amplitude, a NaN after a blow-up),
// the state goes back to the scenario's initial state, with the timer
// stopped, after each `duration / dt` steps: every timed step is a step of
// the scenario as `modalbench run` takes it. Before each reset, a state that
// is divergent (core's divergent(), as a run's) ends the benchmark with an
// error: a diverged engine's steps cost what its NaN arithmetic costs, not
// what the engine does. Reset::kNever (--modalbench_reset=never) lets the
// run go on, to check that the reset does not change the timing.

std::string divergence_message(const State& s, std::int64_t steps, double dt) {
  return fmt::format(
      "diverged within the scenario's duration: after {} steps of dt {} s, theta = {}, x = {}",
      steps, dt, s.theta(), s.x());
}

std::int64_t steps_per_reset(const Scenario& s, double dt, Reset reset) {
  if (reset == Reset::kNever) return INT64_MAX;
  return std::max<std::int64_t>(1, std::llround(s.duration / dt));
}

void set_counters(benchmark::State& state, double dt, std::int64_t resets) {
  const auto steps = static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
  state.counters["dt"] = dt;
  // Times the run went back to the initial state. Left out when none: with
  // repetitions, Google Benchmark's coefficient of variation of a counter
  // that is 0 in every run is 0/0, written as NaN, which is not JSON.
  if (resets > 0) state.counters["resets"] = static_cast<double>(resets);
  // Simulated seconds per CPU second (Google Benchmark's rates divide by CPU time).
  state.counters["real_time_factor"] = benchmark::Counter(steps * dt, benchmark::Counter::kIsRate);
}

// What a benchmark times each iteration.
enum class Timed {
  kStep,          // the adapter's step()
  kStepReadback,  // step() then state(), as run() does each step
  kEngineStep,    // engine_steps(): the engine's own step function alone
};

// Builds the model with the engine's own output kept aside: what it prints
// (a warning for every point-mass model, say) is shown once per engine, on
// one line, instead of once per benchmark and repetition.
BuildResult quiet_build(const EngineVariant& ev, const Scenario& s, double dt) {
  BuildResult built;
  const std::string said =
      one_line_summary(capture_output([&] { built = ev.engine->build(s, *ev.variant, dt, {}); }));
  static std::set<std::string> reported;
  if (!said.empty() && reported.insert(std::string(ev.engine->name)).second) {
    fmt::print(stderr, "modalbench-bench: {} printed while building a model: {}\n", ev.engine->name,
               said);
  }
  return built;
}

// The case's model, or null when it cannot be built, the benchmark ended
// with the reason.
std::unique_ptr<Simulation> build_case(benchmark::State& state, const EngineVariant& ev,
                                       const Scenario& s, double dt) {
  BuildResult built;
  try {
    built = quiet_build(ev, s, dt);
  } catch (const std::exception& e) {
    state.SkipWithError(fmt::format("build failed: {}", e.what()).c_str());
    return nullptr;
  }
  if (!built.simulation) state.SkipWithError(fmt::format("refused: {}", built.refusal).c_str());
  return std::move(built.simulation);
}

struct StepCase {
  EngineVariant ev;
  std::string scenario;
  double dt;  // 0: the scenario's
  Timed timed;
  Reset reset;
};

void run_step_case(benchmark::State& state, const StepCase& c) {
  const Scenario s = find_scenario(c.scenario);
  const double dt = c.dt > 0.0 ? c.dt : s.dt;
  const std::unique_ptr<Simulation> built = build_case(state, c.ev, s, dt);
  if (!built) return;
  Simulation& sim = *built;
  const State initial = s.initial_state();
  sim.set_state(initial);
  const std::int64_t interval = steps_per_reset(s, dt, c.reset);
  std::int64_t since_reset = 0;
  std::int64_t resets = 0;
  // Checks the state before a reset (and at the end); false ends the run.
  auto bounded = [&] {
    const State q = sim.state();
    if (!divergent(q)) return true;
    state.SkipWithError(divergence_message(q, since_reset, dt).c_str());
    return false;
  };
  auto reset = [&] {
    state.PauseTiming();
    const bool ok = bounded();
    if (ok) sim.set_state(initial);
    since_reset = 0;
    ++resets;
    state.ResumeTiming();
    return ok;
  };
  try {
    switch (c.timed) {
      case Timed::kStep:
        for (auto _ : state) {
          if (since_reset == interval && !reset()) break;
          sim.step();
          ++since_reset;
        }
        break;
      case Timed::kStepReadback:
        for (auto _ : state) {
          if (since_reset == interval && !reset()) break;
          sim.step();
          benchmark::DoNotOptimize(sim.state());
          ++since_reset;
        }
        break;
      case Timed::kEngineStep: {
        // Batches of steps, one virtual call each: the engine's step
        // function in the adapter's own loop. A reset comes at the first
        // batch boundary at or past the interval.
        const std::int64_t batch = std::min<std::int64_t>(100, interval);
        while (state.KeepRunningBatch(batch)) {
          if (since_reset >= interval && !reset()) break;
          sim.engine_steps(batch);
          since_reset += batch;
        }
        break;
      }
    }
  } catch (const std::exception& e) {
    state.SkipWithError(fmt::format("the engine threw: {}", e.what()).c_str());
    return;
  }
  if (!state.error_occurred() && bounded()) set_counters(state, dt, resets);
}

// An external engine's case (Engine::external_folder): its steps run in its
// driver's process, where the harness's clock cannot see them, so the
// driver times its own loop (Simulation::timed_loop) in blocks and each
// iteration is given its block's time per step (Google Benchmark's manual
// time, the driver's monotonic clock). Reset as run_step_case does.
// The driver of the last external case run, kept for the next run of the
// same case: Google Benchmark runs a benchmark several times in a row to
// find its iteration count, and each start of a driver (its engine's module
// compiled, its model built) costs more than the runs themselves. One is
// kept at a time; a run of another case replaces it.
struct WarmDriver {
  const StepCase* key = nullptr;
  std::unique_ptr<Simulation> sim;
};
WarmDriver g_warm;

// The case's model, warm: built (or kept from the case's last run) and
// stepped untimed for a while, so that the time is that of the engine's code once
// compiled (a WebAssembly module tiered up, JavaScript optimised), as in a
// run of any length; at the initial state. Null when it cannot be built,
// the benchmark ended with the reason.
Simulation* warm_driver(benchmark::State& state, const StepCase& c, const Scenario& s, double dt,
                        std::int64_t interval) {
  WarmDriver& warm = g_warm;
  const bool readback = c.timed == Timed::kStepReadback;
  if (warm.key != &c || !warm.sim) {
    warm = {};
    std::unique_ptr<Simulation> built = build_case(state, c.ev, s, dt);
    if (!built) return nullptr;
    // Blocks from the initial state until 0.1 s of the driver's time (or
    // 50000 steps) have gone: a short benchmark's few steps are then timed
    // on code as compiled as a long one's.
    const std::int64_t block = std::min<std::int64_t>(2000, interval);
    try {
      double warmed_ns = 0.0;
      for (std::int64_t warmed = 0; warmed_ns < 1e8 && warmed < 50000; warmed += block) {
        built->set_state(s.initial_state());
        warmed_ns += built->timed_loop(block, readback).value_or(1e8);
      }
    } catch (const std::exception& e) {
      state.SkipWithError(fmt::format("the engine threw: {}", e.what()).c_str());
      return nullptr;
    }
    warm = {&c, std::move(built)};
  }
  try {
    warm.sim->set_state(s.initial_state());
  } catch (const std::exception& e) {
    warm = {};
    state.SkipWithError(fmt::format("the engine threw: {}", e.what()).c_str());
    return nullptr;
  }
  return warm.sim.get();
}

void run_driver_case(benchmark::State& state, const StepCase& c) {
  const Scenario s = find_scenario(c.scenario);
  const double dt = c.dt > 0.0 ? c.dt : s.dt;
  const State initial = s.initial_state();
  const bool readback = c.timed == Timed::kStepReadback;
  const std::int64_t interval = steps_per_reset(s, dt, c.reset);
  Simulation* warm = warm_driver(state, c, s, dt, interval);
  if (warm == nullptr) return;
  Simulation& sim = *warm;
  // A block long enough that the loop's own clock reads cost nothing, short
  // enough that a run of a few iterations takes no longer than it needs.
  constexpr std::int64_t kLargestBlock = 10000;
  std::int64_t since_reset = 0, resets = 0, left = 0, done = 0;
  double per_step_seconds = 0.0;
  try {
    for (auto _ : state) {
      if (left == 0) {
        if (since_reset == interval) {
          const State q = sim.state();
          if (divergent(q)) {
            state.SkipWithError(divergence_message(q, since_reset, dt).c_str());
            break;
          }
          sim.set_state(initial);
          since_reset = 0;
          ++resets;
        }
        const std::int64_t remaining = static_cast<std::int64_t>(state.max_iterations) - done;
        const std::int64_t block =
            std::max<std::int64_t>(1, std::min({kLargestBlock, interval - since_reset, remaining}));
        const std::optional<double> ns = sim.timed_loop(block, readback);
        if (!ns) {
          state.SkipWithError("the engine times no loop of its own");
          break;
        }
        per_step_seconds = *ns * 1e-9 / static_cast<double>(block);
        left = block;
        since_reset += block;
      }
      state.SetIterationTime(per_step_seconds);
      --left;
      ++done;
    }
  } catch (const std::exception& e) {
    g_warm = {};  // a driver that failed is not run again
    state.SkipWithError(fmt::format("the engine threw: {}", e.what()).c_str());
    return;
  }
  if (state.error_occurred()) return;
  if (divergent(sim.state())) {
    state.SkipWithError(divergence_message(sim.state(), since_reset, dt).c_str());
    return;
  }
  set_counters(state, dt, resets);
  state.counters["driver_timed"] = 1.0;
}

bool driver_timed(const EngineVariant& ev) { return !ev.engine->external_folder.empty(); }

// The thread's CPU time, ns.
double thread_cpu_ns() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e9 * static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec);
}

// overhead/<variant>/paper: the adapter's step() and the engine's own step
// (engine_steps) timed in alternating blocks of the same number of steps,
// each on its own copy of the system, in one benchmark: whatever else the
// machine does (this one is shared, and its times swing by tens of per cent
// from one second to the next) falls on both alike, so their ratio holds
// where two separate benchmarks' medians do not. The order of the two
// blocks alternates too. One iteration is one block of each; both copies
// reset together after each scenario duration.
void run_overhead_case(benchmark::State& state, const EngineVariant& ev, Reset reset) {
  const Scenario s = find_scenario("paper");
  BuildResult a = quiet_build(ev, s, s.dt);
  BuildResult e = quiet_build(ev, s, s.dt);
  if (!a.simulation || !e.simulation) {
    state.SkipWithError(fmt::format("refused: {}", a.refusal).c_str());
    return;
  }
  Simulation& adapter = *a.simulation;
  Simulation& engine = *e.simulation;
  const State initial = s.initial_state();
  adapter.set_state(initial);
  engine.set_state(initial);
  const std::int64_t interval = steps_per_reset(s, s.dt, reset);
  const std::int64_t block = std::min<std::int64_t>(200, interval);
  std::int64_t since_reset = 0;
  double adapter_ns = 0.0;
  double engine_ns = 0.0;
  bool adapter_first = true;
  auto time_adapter = [&] {
    const double t0 = thread_cpu_ns();
    for (std::int64_t i = 0; i < block; ++i) adapter.step();
    adapter_ns += thread_cpu_ns() - t0;
  };
  auto time_engine = [&] {
    const double t0 = thread_cpu_ns();
    engine.engine_steps(block);
    engine_ns += thread_cpu_ns() - t0;
  };
  try {
    for (auto _ : state) {
      if (since_reset + block > interval) {
        state.PauseTiming();
        const bool left = divergent(adapter.state()) || divergent(engine.state());
        if (left) state.SkipWithError("diverged within the scenario's duration");
        adapter.set_state(initial);
        engine.set_state(initial);
        since_reset = 0;
        state.ResumeTiming();
        if (left) break;
      }
      if (adapter_first) {
        time_adapter();
        time_engine();
      } else {
        time_engine();
        time_adapter();
      }
      adapter_first = !adapter_first;
      since_reset += block;
    }
  } catch (const std::exception& ex) {
    state.SkipWithError(fmt::format("the engine threw: {}", ex.what()).c_str());
    return;
  }
  if (state.error_occurred()) return;
  const double steps = static_cast<double>(state.iterations() * block);
  state.counters["dt"] = s.dt;
  state.counters["step_ns"] = adapter_ns / steps;
  state.counters["engine_step_ns"] = engine_ns / steps;
  state.counters["step_over_engine"] = adapter_ns / engine_ns;
}

// The cost floor: the same equations, stepped by core's integrators with no
// engine at all; reset as the engines are.
template <PlanarState (*kStep)(const Parameters&, const PlanarState&, double, double)>
void run_floor_case(benchmark::State& state, const std::string& scenario, Reset reset_policy) {
  const Scenario sc = find_scenario(scenario);
  const Parameters& p = sc.parameters;
  const double dt = sc.dt;
  const PlanarState initial = sc.initial_state();
  const std::int64_t interval = steps_per_reset(sc, dt, reset_policy);
  PlanarState s = initial;
  std::int64_t since_reset = 0;
  std::int64_t resets = 0;
  for (auto _ : state) {
    if (since_reset == interval) {
      state.PauseTiming();
      const bool left = divergent(s);
      if (left) state.SkipWithError(divergence_message(s, since_reset, dt).c_str());
      s = initial;
      since_reset = 0;
      ++resets;
      state.ResumeTiming();
      if (left) break;
    }
    s = kStep(p, s, dt, static_cast<double>(since_reset) * dt);
    benchmark::DoNotOptimize(s);
    ++since_reset;
  }
  if (!state.error_occurred()) set_counters(state, dt, resets);
}

// Timed in CPU time, Google Benchmark's default (UseRealTime would append
// "/real_time" to every name): every engine here steps in the calling
// thread, and CPU time leaves out the time a shared machine takes away. The
// JSON has the wall time beside it.
void add(const std::string& name, auto&& fn) {
  benchmark::RegisterBenchmark(name.c_str(), std::forward<decltype(fn)>(fn));
}

// Why `ev` refuses scenario `name` at `dt` (0: the scenario's), or "" when
// it builds it (or fails otherwise: that is the benchmark's error to
// report). What the engine prints while building is dropped: the benchmark
// that builds it again reports it (quiet_build), and the binary's own
// output, an error included, stays its own.
std::string refusal(const EngineVariant& ev, const std::string& name, double dt) {
  const Scenario s = find_scenario(name);
  std::string why;
  try {
    capture_output(
        [&] { why = ev.engine->build(s, *ev.variant, dt > 0.0 ? dt : s.dt, {}).refusal; });
  } catch (const std::exception&) {
    return "";
  }
  return why;
}

// Registers a step/ case unless the variant refuses its scenario: a refused
// case is skipped with its reason, a context entry "skipped.<benchmark
// name>" (the console's header and the JSON's context), rather than
// registered to fail with ERROR OCCURRED.
void add_step_case(const std::string& name, const StepCase& c) {
  // An external engine is not asked here: each question would start its
  // driver, for every benchmark of every run of the binary. A refusal of
  // its is the benchmark's error when it runs.
  if (driver_timed(c.ev)) {
    benchmark::RegisterBenchmark(name.c_str(), [c](benchmark::State& st) {
      run_driver_case(st, c);
    })->UseManualTime();
    return;
  }
  if (const std::string why = refusal(c.ev, c.scenario, c.dt); !why.empty()) {
    benchmark::AddCustomContext("skipped." + name, "refused: " + why);
    return;
  }
  add(name, [c](benchmark::State& st) { run_step_case(st, c); });
}

}  // namespace

void register_step_benchmarks(std::span<const double> sweep_dts, Reset reset) {
  const std::vector<EngineVariant> variants = all_variants();
  // The adapter's step, every variant on every scenario at its default dt,
  // then on `paper` at each dt of the default sweep (for the work-precision
  // table); a scenario a variant refuses is skipped with its reason.
  // An external engine's driver starts with each timed run (a WebAssembly
  // module compiled, a model built), so its variants are timed on `paper`
  // alone, at every dt.
  for (const BuiltinScenario& b : builtin_scenarios()) {
    for (const EngineVariant& ev : variants) {
      if (driver_timed(ev) && b.name != "paper") continue;
      add_step_case(fmt::format("step/{}/{}", ev.full_name(), b.name),
                    StepCase{ev, std::string(b.name), 0.0, Timed::kStep, reset});
    }
  }
  const Scenario paper = find_scenario("paper");
  for (double dt : sweep_dts) {
    if (dt == paper.dt) continue;  // that is step/<variant>/paper
    for (const EngineVariant& ev : variants) {
      add_step_case(fmt::format("step/{}/paper/dt={}", ev.full_name(), dt),
                    StepCase{ev, "paper", dt, Timed::kStep, reset});
    }
  }
  // The harness's cost: step and read-back, and the engine's step alone. An
  // external engine's driver loop is the engine's own step already: it has
  // the read-back beside it and no engine_step/ or overhead/.
  for (const EngineVariant& ev : variants) {
    if (driver_timed(ev)) {
      add_step_case(fmt::format("step_readback/{}/paper", ev.full_name()),
                    StepCase{ev, "paper", 0.0, Timed::kStepReadback, reset});
      continue;
    }
    const StepCase readback{ev, "paper", 0.0, Timed::kStepReadback, reset};
    add(fmt::format("step_readback/{}/paper", ev.full_name()),
        [readback](benchmark::State& st) { run_step_case(st, readback); });
    const StepCase engine{ev, "paper", 0.0, Timed::kEngineStep, reset};
    add(fmt::format("engine_step/{}/paper", ev.full_name()),
        [engine](benchmark::State& st) { run_step_case(st, engine); });
  }
  // The adapter's step against the engine's own, side by side.
  for (const EngineVariant& ev : variants) {
    if (driver_timed(ev)) continue;
    add(fmt::format("overhead/{}/paper", ev.full_name()),
        [ev, reset](benchmark::State& st) { run_overhead_case(st, ev, reset); });
  }
  // The cost floor, on every planar scenario: core's planar steps (the
  // ball joint's general ones are not the floor of a tuned step).
  for (const BuiltinScenario& b : builtin_scenarios()) {
    const std::string name(b.name);
    if (find_scenario(name).parameters.joint != Joint::kHinge) continue;
    add(fmt::format("floor/rk4/{}", name),
        [name, reset](benchmark::State& st) { run_floor_case<rk4_step>(st, name, reset); });
    add(fmt::format("floor/semi-implicit-euler/{}", name), [name, reset](benchmark::State& st) {
      run_floor_case<semi_implicit_euler_step>(st, name, reset);
    });
  }
}

}  // namespace modalbench::timing
