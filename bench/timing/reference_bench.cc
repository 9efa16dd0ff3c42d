// Timing of the nonlinear reference: building it over 100 s of the `paper`
// scenario, and evaluating it at 1e5 times spread over that span.
#include <cstdint>

#include <benchmark/benchmark.h>

#include "core/reference.h"
#include "scenarios/scenario.h"

namespace {

constexpr double kSpan = 100.0;  // s

void BM_ReferenceBuild(benchmark::State& state) {
  const modalbench::Scenario s = modalbench::find_scenario("paper");
  std::size_t steps = 0;
  double energy_error = 0.0;
  for (auto _ : state) {
    const modalbench::NonlinearReference ref(s.parameters, s.initial_state(), kSpan);
    steps = ref.steps();
    energy_error = ref.max_relative_energy_error();
    benchmark::DoNotOptimize(steps);
  }
  state.counters["integrator_steps"] = static_cast<double>(steps);
  state.counters["max_rel_energy_error"] = energy_error;
}
BENCHMARK(BM_ReferenceBuild)->Name("reference/build/paper/100s")->Unit(benchmark::kMillisecond);

void BM_ReferenceEvaluate(benchmark::State& state) {
  const modalbench::Scenario s = modalbench::find_scenario("paper");
  const modalbench::NonlinearReference ref(s.parameters, s.initial_state(), kSpan);
  const std::int64_t n = state.range(0);
  const double dt = kSpan / static_cast<double>(n);
  for (auto _ : state) {
    // Times in increasing order, as a run's step times are.
    for (std::int64_t i = 1; i <= n; ++i) {
      benchmark::DoNotOptimize(ref.state(static_cast<double>(i) * dt));
    }
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_ReferenceEvaluate)
    ->Name("reference/evaluate/paper/100s")
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond);

}  // namespace
