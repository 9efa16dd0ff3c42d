// modalbench report: a sweep's results and timings as a report folder
// (bench/report/ does the work).
#include "bench/report/report.h"

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "bench/cli/commands.h"
#include "core/error.h"
#include "core/parse.h"

namespace modalbench::cli {

namespace {

// The options with --gnuplot-timeout (as given; empty: not given) checked.
ReportOptions with_timeout(ReportOptions o, const std::string& timeout) {
  if (timeout.empty()) return o;
  const double t = parse_number(timeout).value_or(std::nan(""));
  if (!std::isfinite(t) || t < 0.0) {
    throw InputError(fmt::format(
        "--gnuplot-timeout {}: must be a number of seconds >= 0 (0: no limit; default {})",
        printable(timeout, 40), report::kGnuplotTimeout));
  }
  o.gnuplot_timeout = t;
  return o;
}

}  // namespace

int run_report(const ReportOptions& o) {
  report::write_report(o);
  return 0;
}

Command add_report_command(CLI::App& app) {
  auto o = std::make_shared<ReportOptions>();
  auto timeout = std::make_shared<std::string>();
  CLI::App* report = app.add_subcommand(
      "report",
      "Write a sweep's comparison report: index.html and README.md with figures and tables");
  report->add_option("results", o->results, "The sweep's results folder")
      ->required()
      ->type_name("RESULTS_DIR");
  report
      ->add_option("--bench", o->bench,
                   "modalbench-bench's JSON (--benchmark_out), for the cost figures and ranking")
      ->type_name("BENCH.json");
  report->add_option("--out", o->out, "Report folder (replaced whole if it is one)")
      ->required()
      ->type_name("REPORT_DIR");
  report->add_option("--gnuplot", o->gnuplot, "gnuplot to draw the figures with")
      ->type_name("PATH");
  report
      ->add_option("--gnuplot-timeout", *timeout,
                   fmt::format("Seconds one gnuplot run may take before the report fails "
                               "(default {}; 0: no limit)",
                               report::kGnuplotTimeout))
      ->type_name("SECONDS");
  report
      ->add_option("--frf", o->frf,
                   "modalbench frf results folders, for the Bode plots and resonance peaks")
      ->type_name("DIR...");
  report
      ->add_option("--baseline", o->baseline,
                   "An earlier run's results folder: adds \"What changed\" against it")
      ->type_name("OLD_DIR");
  report
      ->add_option("--baseline-bench", o->baseline_bench,
                   "The earlier run's modalbench-bench JSON, for the time per step (with --bench)")
      ->type_name("BENCH.json");
  return {report, [o, timeout] { return run_report(with_timeout(*o, *timeout)); }};
}

}  // namespace modalbench::cli
