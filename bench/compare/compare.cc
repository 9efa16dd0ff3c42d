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
}

}  // namespace

Comparison compare_runs(const Options& o) {
  check_options(o);
  Comparison c;
  c.before_dir = o.before;
  c.after_dir = o.after;
  c.bench_before = o.bench_before;
  c.bench_after = o.bench_after;
  c.tolerance = o.tolerance;
  const detail::Run before = detail::read_run(o.before, "BEFORE_DIR", c.problems);
  const detail::Run after = detail::read_run(o.after, "AFTER_DIR", c.problems);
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
