// `modalbench stability`: the stability search of engine variants on one
// scenario, each variant in a child process of its own and each of its
// trials in a child of that (a blow-up may crash an engine), and the
// results: a table, JSON, and stability.json and stability.csv.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "bench/records/json.h"
#include "bench/records/stability.h"
#include "bench/stability/stability.h"
#include "engines/registry.h"

namespace modalbench::stability {

/// Every engine:variant that one of `patterns` (fnmatch globs, or names)
/// matches, in registry order of first match. Throws InputError naming
/// `option` and the pattern that matches nothing.
std::vector<EngineVariant> expand_variants(const std::vector<std::string>& patterns,
                                           const std::string& option);

struct Settings {
  std::vector<EngineVariant> variants;
  Scenario scenario;
  EngineOptions options;   ///< for every variant (its engine must know them)
  std::size_t jobs = 1;    ///< variants at a time
  double timeout = 300.0;  ///< per trial, s: one that outlives it counts as unstable
  SearchSettings search;
};

/// One variant's search.
struct VariantResult {
  std::string variant;  ///< "engine:variant"
  /// "found", "stable_at_cap", "unstable_everywhere", "refused" (the engine
  /// cannot build the scenario), "failed" (a trial failed otherwise).
  std::string status;
  std::string message;
  SearchResult search;
  Theory theory;
  double omega_2 = 0.0;  ///< rad/s, the highest natural frequency (|lambda| when damped)
  double wall_seconds = 0.0;
};

/// Builds each variant once at the scenario's dt, so that an engine option
/// a variant does not know is refused (InputError) before any search runs.
void check_options(const Settings& s);

/// Runs the searches, `jobs` variants at a time, with progress on stderr.
/// A SIGINT or SIGTERM stops them: throws std::runtime_error.
std::vector<VariantResult> run_searches(const Settings& s);

/// The results as stability.json's record: the scenario, omega_2, and per
/// variant dt_max (s), omega_dt_max, theory (none where none), the ratio,
/// the status and every trial.
StabilityRecord results_record(const Scenario& scenario, const std::vector<VariantResult>& results);

/// results_record's JSON object, as stability.json holds it.
Json results_json(const Scenario& scenario, const std::vector<VariantResult>& results);

/// The same as CSV: a row per variant.
std::string results_csv(const Scenario& scenario, const std::vector<VariantResult>& results);

/// The table printed on stdout.
std::string results_table(const Scenario& scenario, const std::vector<VariantResult>& results);

/// Writes stability.json and stability.csv into `out` (created, an empty
/// folder or an earlier stability output), built beside it and renamed into
/// place (OutputFolder); `option` names `out` in messages.
void write_results(const std::string& out, const Scenario& scenario,
                   const std::vector<VariantResult>& results, const std::string& option = "--out");

/// The sweep's stability search (`sweep --stability`): every variant of
/// `variants` on each of `scenarios`, `jobs` variants at a time, into
/// `out`/stability/<scenario name>/ (each replaced whole). Returns the
/// number of searches that failed.
std::size_t sweep_stability(const std::vector<std::string>& variants,
                            const std::vector<Scenario>& scenarios, const std::string& out,
                            std::size_t jobs);

/// Checks, before a sweep's jobs run, that `sweep --stability` may write
/// `out`/stability/<name> for each of `scenarios` (names or paths): absent,
/// empty or an earlier stability output. Throws InputError otherwise.
void check_sweep_stability(const std::string& out, const std::vector<std::string>& scenarios,
                           std::optional<double> duration);

/// The override of a scenario's duration a sweep's --duration makes (none
/// without one): a scenario file may then leave its duration out.
std::vector<Override> sweep_duration(std::optional<double> duration);

/// Throws InputError unless `out` is a new or empty folder whose parent
/// exists, or an earlier stability output as it was written
/// (check_output_folder).
void check_out(const std::string& out, const std::string& option);

}  // namespace modalbench::stability
