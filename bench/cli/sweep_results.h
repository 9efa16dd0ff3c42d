// What the report needs of a sweep's own computations, so that it reads a
// results folder exactly as the sweep wrote it.
#pragma once

#include <string>

#include "bench/cli/json.h"

namespace modalbench::cli {

/// The rows of convergence.csv for summary.json's rows: each variant's
/// observed order on each scenario (see sweep.cc for the fit).
Json convergence_rows(const Json& summary);

/// summary.json's rows rebuilt from a results folder's job folders, for the
/// sweep its manifest.json describes (jobs without a status.json are
/// "not_run"). Throws InputError when the manifest's inputs do not resolve.
Json rebuild_summary(const std::string& results_dir, const Json& manifest);

}  // namespace modalbench::cli
