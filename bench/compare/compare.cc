// compare_runs: reads both runs, matches their jobs, and fills the
// comparison step by step (the steps are in the other files of this folder).
#include "bench/compare/compare.h"

#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "bench/compare/internal.h"
#include "bench/records/benchmark_results.h"
#include "core/error.h"

namespace modalbench::compare {

std::string format_number(double v) {
  if (std::isnan(v)) return "-";
  return fmt::format("{:.4g}", v);
}

std::string format_relative(double v) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return v > 0 ? "+inf" : "-inf";
  if (v == 0.0) return "0";
  const double pct = 100.0 * v;
  return std::abs(pct) >= 0.01 ? fmt::format("{:+.3g}%", pct) : fmt::format("{:+.2e}%", pct);
}

namespace {

// The options, checked before any file is read.
void check_options(const Options& o) {
  if (!std::isfinite(o.tolerance) || o.tolerance < 0.0) {
    throw InputError(
        fmt::format("--tolerance {}: must be a relative tolerance >= 0, e.g. 1e-6", o.tolerance));
  }
  if (o.bench_before.empty() != o.bench_after.empty()) {
    throw InputError(fmt::format(
        "{}: give both --bench-before and --bench-after, or neither (the time per step compares "
        "two benchmarks)",
        o.bench_before.empty() ? "--bench-after " + o.bench_after
                               : "--bench-before " + o.bench_before));
  }
  if (o.variant_before.empty() != o.variant_after.empty()) {
    throw InputError(
        "--variants: give two variants, the before run's and the after run's "
        "(e.g. --variants mujoco:euler,mujoco3:euler)");
  }
  for (const std::string& v : {o.variant_before, o.variant_after}) {
    const std::size_t colon = v.find(':');
    if (!v.empty() && (colon == 0 || colon == std::string::npos || colon + 1 == v.size() ||
                       v.find(':', colon + 1) != std::string::npos)) {
      throw InputError(fmt::format(
          "--variants {}: not a variant: give engine:variant, as modalbench list names it", v));
    }
  }
}

}  // namespace

Comparison compare_runs(const Options& o) {
  check_options(o);
  Comparison c;
  c.before_dir = o.before;
  c.after_dir = o.after;
  c.bench_before = o.bench_before;
  c.bench_after = o.bench_after;
  c.variant_before = o.variant_before;
  c.variant_after = o.variant_after;
  c.tolerance = o.tolerance;
  const detail::Run before = detail::read_run(o.before, "BEFORE_DIR", c.problems, o.variant_before);
  const detail::Run after = detail::read_run(o.after, "AFTER_DIR", c.problems, o.variant_after);
  std::optional<BenchmarkResults> bb, ba;
  if (!o.bench_before.empty()) {
    bb = read_benchmark_results(o.bench_before);
    ba = read_benchmark_results(o.bench_after);
  }
  detail::compare_versions(c, before, after);
  if (bb && ba) detail::compare_benchmark_context(c, *bb, *ba);

  const std::vector<detail::JobPair> pairs = detail::match_jobs(c, before, after);
  c.matched = pairs.size();
  detail::compare_jobs(c, before, after, pairs, o.tolerance);
  detail::compare_engine_options(c, before, after, pairs);
  detail::compare_orders(c, before, after, o.tolerance);
  detail::sort_metrics(c);
  if (bb && ba) detail::compare_timing(c, *bb, *ba);
  return c;
}

}  // namespace modalbench::compare
