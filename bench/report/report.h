// modalbench report: a sweep's results (and, optionally, modalbench-bench's
// timings) as one page of figures and tables, index.html and README.md, for
// every engine variant: the paper's Figures 6 to 10 for each, then the
// engines against each other. Every statement the report makes is computed
// from the numbers of the run it reads.
#pragma once

#include <string>
#include <vector>

#include "bench/report/plot.h"

namespace modalbench::report {

struct Options {
  std::string results;  ///< a sweep's results folder
  std::string bench;    ///< modalbench-bench's JSON, or empty
  std::string out;      ///< the report folder (replaced whole)
  std::string gnuplot;  ///< gnuplot's path; empty: the one found at configuration
  double gnuplot_timeout = kGnuplotTimeout;  ///< seconds one gnuplot run may take; 0: no limit
  std::vector<std::string> frf;  ///< `modalbench frf` results folders, for the Bode plots
  std::string baseline;          ///< an earlier run's results folder, for "What changed"; or empty
  std::string baseline_bench;    ///< its modalbench-bench JSON, or empty
};

/// Writes the report. Throws InputError for unusable inputs (nothing to
/// report, a damaged benchmark file, an --out that is not a report's) and
/// std::runtime_error when gnuplot is missing, fails or runs past its
/// time-out. SIGINT and SIGTERM while it works kill its gnuplot runs, remove
/// the folder being built and throw Interrupted.
void write_report(const Options& o);

}  // namespace modalbench::report
