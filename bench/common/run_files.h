// What one run writes: its metrics.json and trajectory.csv, the same for
// `modalbench run --out` and for every job of a sweep.
#pragma once

#include <cstdint>
#include <string>

#include "bench/common/json.h"
#include "engines/registry.h"
#include "engines/run.h"

namespace modalbench {

/// The version of the results format (docs/results-format.md) that
/// metrics.json, summary.csv/summary.json and manifest.json carry as
/// `format_version`: raised when a field is renamed, removed or changes its
/// meaning, not when one is added.
inline constexpr int kResultsFormatVersion = 1;

/// metrics.json of a run: its inputs, errors against both references,
/// energy and constraint drift, measured frequencies and growth rates, the
/// engine's info and statistics (docs/model.md, "Metrics").
Json metrics_json(const RunResult& r);

/// The lines `run` and `score` print after their first: the theta and x
/// errors against both references, the energy drift, the constraint drift
/// when there is one, and each mode's measured frequency and growth rate.
std::string measurements_text(const RunResult& r);

/// Writes `folder`/trajectory.csv (every `every`th step and the last, with
/// `digits` significant digits, 0: exact) and then `metrics` (metrics_json of
/// `r`) as `folder`/metrics.json, whose presence marks a complete result.
/// Each file is written whole or not at all.
void write_run_files(const RunResult& r, const Json& metrics, const std::string& folder,
                     std::int64_t every, int digits);

/// For the sweep's tests: MODALBENCH_TEST_FAULT=engine:variant=abort|segv|hang
/// makes a run of that variant abort, crash or hang before it starts, as a
/// misbehaving engine would.
void inject_test_fault(const EngineVariant& ev);

}  // namespace modalbench
