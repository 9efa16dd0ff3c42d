// `modalbench timing`: what modalbench-bench measured, as a table of the
// time per step with the harness's overhead and the cost floor.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench/cli/commands.h"
#include "bench/records/benchmark_results.h"
#include "bench/records/json.h"
#include "core/error.h"

namespace modalbench::cli {
namespace {

// The adapter's step may cost this much more than the engine's own.
constexpr double kOverheadLimit = 1.03;

// The mark of a variant timed by its engine's driver, and its footnote.
constexpr const char* kDriverMark = " \u2020";
constexpr const char* kDriverNote =
    "\u2020 measured by the engine's driver, in its own process: its own stepping loop's time "
    "per step, not Google Benchmark's around the adapter (docs/timing.md)";

std::string ns_text(const BenchmarkTiming* t) {
  if (t == nullptr) return "-";
  if (!t->error.empty()) return "error";
  return fmt::format("{:.1f}", t->ns_per_step);
}

Json number_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

// overhead/'s ratio of the adapter's step to the engine's own, timed in
// alternating blocks: the one that holds on a noisy machine.
double side_by_side(const BenchmarkTiming* t) {
  if (t == nullptr || !t->error.empty()) return NAN;
  const auto it = t->counters.find("step_over_engine");
  return it == t->counters.end() ? NAN : it->second;
}

double ratio(const BenchmarkTiming* a, const BenchmarkTiming* b) {
  if (a == nullptr || b == nullptr || !a->error.empty() || !b->error.empty()) return NAN;
  return a->ns_per_step / b->ns_per_step;
}

std::string context_value(const BenchmarkResults& r, const std::string& key) {
  const auto it = r.context.find(key);
  return it == r.context.end() ? "unknown" : it->second;
}

// The timings sorted by name: randomly interleaved repetitions finish, and
// are written, in no useful order.
std::vector<BenchmarkTiming> sorted(std::vector<BenchmarkTiming> v) {
  std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  return v;
}

}  // namespace

int run_timing(const TimingOptions& options) {
  const BenchmarkResults r = read_benchmark_results(options.bench);
  const std::vector<BenchmarkTiming> timings = sorted(r.timings);
  // Every variant with any of its per-step timings on `paper` at its dt (a
  // run filtered to overhead/ alone still gets its rows).
  std::vector<std::string> variants;
  for (const BenchmarkTiming& t : timings) {
    const bool per_step = t.kind == "step" || t.kind == "step_readback" ||
                          t.kind == "engine_step" || t.kind == "overhead";
    if (per_step && t.scenario == "paper" && t.name.find("/dt=") == std::string::npos &&
        std::find(variants.begin(), variants.end(), t.subject) == variants.end()) {
      variants.push_back(t.subject);
    }
  }
  std::sort(variants.begin(), variants.end());

  Json rows = Json::array();
  std::string table;
  int over = 0;
  int drivers = 0;
  for (const std::string& v : variants) {
    const BenchmarkTiming* step = r.find("step", v, "paper");
    const BenchmarkTiming* readback = r.find("step_readback", v, "paper");
    const BenchmarkTiming* engine = r.find("engine_step", v, "paper");
    const double q = side_by_side(r.find("overhead", v, "paper"));
    const bool too_much = std::isfinite(q) && q > kOverheadLimit;
    const bool driver = driver_timed(r, v);
    drivers += driver ? 1 : 0;
    over += too_much ? 1 : 0;
    // (max - min) / median over the repetitions: the noise a ratio is read
    // against.
    const double spread = step != nullptr && step->repetitions > 1 && step->error.empty()
                              ? (step->ns_max - step->ns_min) / step->ns_per_step
                              : NAN;
    rows.push_back({{"variant", v},
                    {"step_ns", number_or_null(step ? step->ns_per_step : NAN)},
                    {"step_readback_ns", number_or_null(readback ? readback->ns_per_step : NAN)},
                    {"engine_step_ns", number_or_null(engine ? engine->ns_per_step : NAN)},
                    {"step_over_engine", number_or_null(ratio(step, engine))},
                    {"readback_over_engine", number_or_null(ratio(readback, engine))},
                    {"step_over_engine_side_by_side", number_or_null(q)},
                    {"repetitions", step ? step->repetitions : 0},
                    {"error", step ? step->error : ""},
                    {"driver_timed", driver}});
    table += fmt::format("| {}{} | {} | {} | {} | {} | {} | {} |\n", v, driver ? kDriverMark : "",
                         ns_text(step), ns_text(readback), ns_text(engine),
                         std::isfinite(spread) ? fmt::format("{:.1f} %", 100 * spread) : "-",
                         std::isfinite(q) ? fmt::format("{:.3f}", q) : "-",
                         too_much ? fmt::format("over {:.0f} %", 100 * (kOverheadLimit - 1)) : "");
  }
  if (!options.csv.empty()) {
    write_csv(options.csv,
              {"variant", "step_ns", "step_readback_ns", "engine_step_ns", "step_over_engine",
               "readback_over_engine", "step_over_engine_side_by_side", "repetitions", "error",
               "driver_timed"},
              rows);
  }

  fmt::print("{}: {} on {} ({} cores at {} MHz), modalbench {} ({} build, reset: {})\n\n", r.path,
             context_value(r, "date"), context_value(r, "cpu_model"), context_value(r, "num_cpus"),
             context_value(r, "mhz_per_cpu"), context_value(r, "modalbench_commit").substr(0, 12),
             context_value(r, "build_type"), context_value(r, "reset"));
  fmt::print("Time per step on `paper` at its dt, CPU ns, median of the repetitions:\n\n");
  fmt::print(
      "| variant | step | step + read-back | engine's own step | step's spread | step / engine, "
      "side by side | |\n");
  fmt::print("|---|---:|---:|---:|---:|---:|---|\n{}", table);
  if (drivers > 0) fmt::print("\n{}.\n", kDriverNote);
  fmt::print("\nThe cost floor (core's integrators on the same equations), CPU ns per step:\n\n");
  fmt::print("| scenario | rk4 | semi-implicit-euler |\n|---|---:|---:|\n");
  for (const BenchmarkTiming& t : timings) {
    if (t.kind != "floor" || t.subject != "rk4") continue;
    fmt::print("| {} | {} | {} |\n", t.scenario, ns_text(&t),
               ns_text(r.find("floor", "semi-implicit-euler", t.scenario)));
  }
  if (over > 0) {
    fmt::print(stderr,
               "timing: {} variant(s) whose step costs more than {:.0f} % over the "
               "engine's own\n",
               over, 100 * (kOverheadLimit - 1));
  }
  return 0;
}

Command add_timing_command(CLI::App& app) {
  auto o = std::make_shared<TimingOptions>();
  CLI::App* timing = app.add_subcommand(
      "timing",
      "Tabulate a modalbench-bench JSON: time per step, the harness's overhead, the floor");
  timing->add_option("bench", o->bench, "modalbench-bench --benchmark_format=json output")
      ->required()
      ->type_name("BENCH.json");
  timing->add_option("--csv", o->csv, "Also write the table as CSV")->type_name("FILE");
  return {timing, [o] { return run_timing(*o); }};
}

}  // namespace modalbench::cli
