// stability.json (docs/stability.md): each variant's stability search on
// one scenario, with its boundary beside the theory and every trial.
// Written by `modalbench stability` and `sweep --stability`; read by the
// report's stability section. The search's processes send their parents
// the same trial and search objects through pipes, read back here too.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "bench/records/json.h"

namespace modalbench {

/// The outcomes a trial may hold, and the statuses a variant's search may.
extern const std::vector<std::string> kTrialOutcomes;
extern const std::vector<std::string> kSearchStatuses;

/// One trial at one dt. The growth test's measurements are NaN where the
/// file holds null (none was measured, or not finite).
struct StabilityTrial {
  double dt = 0.0;
  std::string outcome;  ///< one of kTrialOutcomes
  std::int64_t steps = 0;
  double spectral_radius = std::numeric_limits<double>::quiet_NaN();
  double run_growth = std::numeric_limits<double>::quiet_NaN();
  double envelope_ratio = std::numeric_limits<double>::quiet_NaN();
  std::string message;  ///< why, for diverged, crashed and failed
};

/// What a trial's process sends back: its trial, or why there is none.
struct TrialReply {
  std::optional<StabilityTrial> trial;
  std::optional<std::string> refused;  ///< the engine refuses the scenario: why
  std::optional<std::string> failed;   ///< the trial could not run: why
};

/// One variant's search as its process reports it.
struct StabilitySearch {
  std::string status;  ///< one of kSearchStatuses
  std::string message;
  std::optional<double> dt_max;        ///< largest stable dt found, s
  std::optional<double> dt_unstable;   ///< smallest unstable dt found, s
  std::vector<StabilityTrial> trials;  ///< in the order run
};

/// One variant's entry of stability.json: its search, its boundary as
/// omega_2 dt_max beside the theory, and the search's wall time.
struct StabilityVariant {
  std::string variant;  ///< "engine:variant"
  StabilitySearch search;
  std::optional<double> omega_dt_max;
  std::optional<double> theory;  ///< omega_2 h at the theory's boundary; none without a theory
  std::string theory_formula;
  std::optional<double> ratio;  ///< omega_dt_max / theory
  double wall_seconds = 0.0;
};

struct StabilityRecord {
  std::string scenario;
  double duration = 0.0, dt = 0.0;
  double omega_2 = 0.0;  ///< rad/s, the highest natural frequency
  double zeta_2 = std::numeric_limits<double>::quiet_NaN();  ///< NaN where null
  double growth_limit = 0.0, amplitude_scale = 0.0;
  std::vector<StabilityVariant> variants;
};

Json to_json(const StabilityTrial& t);
Json to_json(const TrialReply& r);
Json to_json(const StabilitySearch& s);
/// stability.json's object for `s`.
Json to_json(const StabilityRecord& s);

/// Read what `to_json` wrote; `source` names the file or the process in
/// errors. Each throws InputError naming it and the field for any other
/// shape. Nullable numbers read as none (NaN) where null or absent.
TrialReply trial_reply_from_json(const Json& j, const std::string& source);
StabilitySearch search_from_json(const Json& j, const std::string& source);
StabilityRecord stability_from_json(const Json& j, const std::string& file);

/// Reads a stability.json (see stability_from_json).
StabilityRecord read_stability_record(const std::string& path);

}  // namespace modalbench
