// frf.json (docs/frf.md): what `modalbench frf` ran (engine, scenario, the
// grid and the spans), each point's status, and each mode's resonance peak
// beside the exact one. Written by `modalbench frf`; read by the report's
// frequency response section.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "bench/records/json.h"
#include "core/model.h"

namespace modalbench {

/// One sampled or exact resonance peak; omega and height NaN when none was found.
struct FrfPeak {
  bool found = false;
  double omega = std::numeric_limits<double>::quiet_NaN();   ///< rad/s
  double height = std::numeric_limits<double>::quiet_NaN();  ///< of the peak's quantity (peak_of)
};

/// One forcing frequency of the grid: how its run ended and its spans.
struct FrfPoint {
  double omega = 0.0;  ///< rad/s
  std::string status;  ///< ok, diverged, crashed, timed_out or failed
  std::string message;
  double settle_seconds = 0.0;
  int fit_periods = 0;  ///< whole forcing periods fitted
  double fit_seconds = 0.0;
  std::int64_t steps = 0;
};

/// The statuses a point may hold.
extern const std::vector<std::string> kFrfPointStatuses;

/// One mode's frequencies and its peaks. Values the file holds as null (no
/// peak, a relative error without one) are NaN, and so are the frequencies
/// that older files do not name (they are unknown, not recomputed).
struct FrfModePeaks {
  int mode = 1;                                                           ///< 1 or 2
  double omega_rad_s = std::numeric_limits<double>::quiet_NaN();          ///< undamped omega
  double natural_omega_rad_s = std::numeric_limits<double>::quiet_NaN();  ///< |lambda|
  double damped_omega_rad_s = std::numeric_limits<double>::quiet_NaN();   ///< Im(lambda)
  double zeta = std::numeric_limits<double>::quiet_NaN();
  FrfPeak exact, engine, reference, exact_sampled;
  /// (sampled - exact) / exact of the peak's frequency and height.
  double engine_shift = std::numeric_limits<double>::quiet_NaN();
  double engine_height_error = std::numeric_limits<double>::quiet_NaN();
  double reference_shift = std::numeric_limits<double>::quiet_NaN();
  double reference_height_error = std::numeric_limits<double>::quiet_NaN();
  double grid_shift = std::numeric_limits<double>::quiet_NaN();
  double grid_height_error = std::numeric_limits<double>::quiet_NaN();
};

struct FrfRecord {
  std::string engine, variant, scenario, scenario_source;
  double dt = 0.0;
  /// The scenario's, written with Omega null (each point has its own). The
  /// damping and forcing are NaN where an older file does not give them.
  Parameters parameters;
  InitialConditions initial;
  std::string grid_source;          ///< "default" or "--omega"
  std::vector<double> grid;         ///< the forcing frequencies, rad/s
  double slowest_decay_time = 0.0;  ///< s
  /// How the spans were chosen, one line each.
  std::string settle_rule, fit_rule, initial_state_rule;
  std::vector<FrfPoint> points;
  std::string peak_of;  ///< the quantity the peaks are of: "|theta| / F0 (rad/N)" or per T0
  std::vector<FrfModePeaks> peaks;

  std::string full_name() const { return engine + ":" + variant; }
};

/// frf.json's object for `f`.
Json to_json(const FrfRecord& f);

/// Reads a frf.json. Throws InputError naming the file and the field when
/// it is missing, not JSON, or of another shape.
FrfRecord read_frf_record(const std::string& path);

/// Reads the object `j` of a frf.json (`file` names it in errors).
FrfRecord frf_from_json(const Json& j, const std::string& file);

}  // namespace modalbench
