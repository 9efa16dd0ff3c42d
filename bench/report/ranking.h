// The ranking of engines on this problem: for each accuracy target the
// engine fastest to reach it, for each cost budget the most accurate within
// it, from the work-precision points of the report's data.
#pragma once

#include "bench/report/data.h"

namespace modalbench::report {

/// The ranking of r's engines (needs r.work).
Ranking rank_engines(const Report& r);

}  // namespace modalbench::report
