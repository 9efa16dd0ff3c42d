// modalbench report: a sweep's results and timings as a report folder
// (bench/report/ does the work).
#include "bench/report/report.h"
#include "bench/cli/commands.h"

namespace modalbench::cli {

int run_report(const ReportOptions& o) {
  report::write_report(o);
  return 0;
}

}  // namespace modalbench::cli
