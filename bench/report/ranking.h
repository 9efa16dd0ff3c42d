// The ranking of engines on this problem: for each accuracy target (1e-3,
// 1e-6, 1e-9 rad, those some variant reaches) the engine whose cheapest
// variant reaches it at the least cost to accuracy (bench/cost/cost.h:
// interpolated on the variant's work-precision points in its asymptotic
// range), for each cost budget the most accurate within it, from the
// work-precision points of the report's data.
#pragma once

#include "bench/report/data.h"

namespace modalbench::report {

/// The ranking of r's engines (needs r.work).
Ranking rank_engines(const Report& r);

}  // namespace modalbench::report
