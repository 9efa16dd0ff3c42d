// Convergence order: each variant's observed order on each scenario, from a
// sweep's summary rows.
#pragma once

#include <vector>

#include "bench/records/convergence.h"
#include "bench/records/json.h"
#include "bench/records/summary.h"
#include "bench/records/variant_info.h"

namespace modalbench::sweep {

/// The rows of convergence.csv for a sweep's summary rows: per variant and
/// scenario, the least-squares slope of log(RMS theta error against the
/// nonlinear reference) on log(dt), over the steps in the asymptotic range
/// (the jobs that ran to the end with an error below a tenth of the peak,
/// from the coarsest such step to the finest at which the error still
/// falls by more than max(sqrt(s), s^(p - 1)) for step ratio s and nominal
/// order p; below that it has met its round-off floor).
/// Variants under accuracy control get no order. Each variant's nominal
/// order and step control are those `variants` record (a results folder's
/// manifest, an external job's metrics); null for a variant they lack.
std::vector<ConvergenceRow> convergence_rows(const std::vector<SummaryRow>& summary,
                                             const std::vector<VariantInfo>& variants);

}  // namespace modalbench::sweep
