// floor_check/: the cost floor against straight-line code. Core's steppers
// (core/integrators.h) are the floor the report divides every engine's cost
// by; they are only a floor if the optimiser makes of them what it makes of
// the same scheme written out by hand in one function. Each benchmark times
// blocks of both, alternating, on two copies of the state, so that the
// ratio holds on a shared machine; counters core_ns, straight_ns and
// core_over_straight.
#include "bench/timing/floor_bench.h"

#include <chrono>
#include <cmath>
#include <string>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "core/integrators.h"
#include "scenarios/scenario.h"

namespace modalbench::timing {

namespace {

// The same equations as core/model.h, written out in the step itself.
[[gnu::noinline]] PlanarState straight_semi_implicit_euler(const Parameters& p,
                                                           const PlanarState& s, double dt) {
  const double si = std::sin(s.theta), co = std::cos(s.theta);
  const double e = s.x - p.a * si;
  const double inertia = p.m1 * p.L * p.L + 0.4 * p.m1 * p.bob_radius * p.bob_radius;
  const double thetadot =
      s.thetadot + dt * ((-p.m1 * p.g * p.L * si + p.k * p.a * co * e) / inertia);
  const double xdot = s.xdot + dt * (-p.k * e / p.m2);
  return {s.theta + dt * thetadot, s.x + dt * xdot, thetadot, xdot};
}

[[gnu::noinline]] PlanarState straight_rk4(const Parameters& p, const PlanarState& s, double dt) {
  const double inertia = p.m1 * p.L * p.L + 0.4 * p.m1 * p.bob_radius * p.bob_radius;
  const double h = 0.5 * dt;
  // Stage 1.
  double si = std::sin(s.theta), co = std::cos(s.theta), e = s.x - p.a * si;
  const double a1 = (-p.m1 * p.g * p.L * si + p.k * p.a * co * e) / inertia;
  const double b1 = -p.k * e / p.m2;
  // Stage 2, at s + h k1.
  const double t2 = s.theta + h * s.thetadot, x2 = s.x + h * s.xdot;
  const double td2 = s.thetadot + h * a1, xd2 = s.xdot + h * b1;
  si = std::sin(t2), co = std::cos(t2), e = x2 - p.a * si;
  const double a2 = (-p.m1 * p.g * p.L * si + p.k * p.a * co * e) / inertia;
  const double b2 = -p.k * e / p.m2;
  // Stage 3, at s + h k2.
  const double t3 = s.theta + h * td2, x3 = s.x + h * xd2;
  const double td3 = s.thetadot + h * a2, xd3 = s.xdot + h * b2;
  si = std::sin(t3), co = std::cos(t3), e = x3 - p.a * si;
  const double a3 = (-p.m1 * p.g * p.L * si + p.k * p.a * co * e) / inertia;
  const double b3 = -p.k * e / p.m2;
  // Stage 4, at s + dt k3.
  const double t4 = s.theta + dt * td3, x4 = s.x + dt * xd3;
  const double td4 = s.thetadot + dt * a3, xd4 = s.xdot + dt * b3;
  si = std::sin(t4), co = std::cos(t4), e = x4 - p.a * si;
  const double a4 = (-p.m1 * p.g * p.L * si + p.k * p.a * co * e) / inertia;
  const double b4 = -p.k * e / p.m2;
  const double w = dt / 6.0;
  return {s.theta + w * (s.thetadot + 2 * td2 + 2 * td3 + td4),
          s.x + w * (s.xdot + 2 * xd2 + 2 * xd3 + xd4),
          s.thetadot + w * (a1 + 2 * a2 + 2 * a3 + a4), s.xdot + w * (b1 + 2 * b2 + 2 * b3 + b4)};
}

// Core's steppers, called as the floor/ benchmarks call them: through a
// function pointer the compiler cannot see through, one step per call.
[[gnu::noinline]] PlanarState core_semi_implicit_euler(const Parameters& p, const PlanarState& s,
                                                       double dt) {
  return semi_implicit_euler_step(p, s, dt);
}
[[gnu::noinline]] PlanarState core_rk4(const Parameters& p, const PlanarState& s, double dt) {
  return rk4_step(p, s, dt);
}

using Stepper = PlanarState (*)(const Parameters&, const PlanarState&, double);

// Steps of each per block; both copies restart from the initial state after
// each scenario duration, outside the timed blocks.
constexpr int kBlock = 1000;

double block_ns(Stepper step, const Parameters& p, PlanarState& s, double dt) {
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < kBlock; ++i) {
    s = step(p, s, dt);
    benchmark::DoNotOptimize(s);
  }
  return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
}

void run_floor_check(benchmark::State& state, Stepper core, Stepper straight) {
  const Scenario sc = find_scenario("paper");
  const Parameters& p = sc.parameters;
  const PlanarState initial = sc.initial_state();
  const std::int64_t blocks_per_reset = std::max<std::int64_t>(1, sc.steps(sc.dt) / kBlock);
  PlanarState a = initial, b = initial;
  double core_ns = 0.0, straight_ns = 0.0;
  std::int64_t n = 0;
  for (auto _ : state) {
    if (n % blocks_per_reset == 0) {
      state.PauseTiming();
      a = initial;
      b = initial;
      state.ResumeTiming();
    }
    // The order alternates, so that neither always runs on a warmer cache.
    if (n % 2 == 0) {
      core_ns += block_ns(core, p, a, sc.dt);
      straight_ns += block_ns(straight, p, b, sc.dt);
    } else {
      straight_ns += block_ns(straight, p, b, sc.dt);
      core_ns += block_ns(core, p, a, sc.dt);
    }
    ++n;
  }
  // Both schemes compute the same numbers: a check that the straight-line
  // versions are the same scheme, not a cheaper one.
  if (a.theta != b.theta || a.x != b.x) {
    state.SkipWithError(
        fmt::format("the straight-line step differs from core's: theta {} vs {}", b.theta, a.theta)
            .c_str());
    return;
  }
  const double steps = static_cast<double>(n) * kBlock;
  state.counters["core_ns"] = core_ns / steps;
  state.counters["straight_ns"] = straight_ns / steps;
  state.counters["core_over_straight"] = core_ns / straight_ns;
}

}  // namespace

void register_floor_check_benchmarks() {
  benchmark::RegisterBenchmark("floor_check/semi-implicit-euler/paper", [](benchmark::State& s) {
    run_floor_check(s, core_semi_implicit_euler, straight_semi_implicit_euler);
  });
  benchmark::RegisterBenchmark("floor_check/rk4/paper", [](benchmark::State& s) {
    run_floor_check(s, core_rk4, straight_rk4);
  });
}

}  // namespace modalbench::timing
